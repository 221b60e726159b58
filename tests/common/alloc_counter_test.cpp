#include "alloc_counter.h"

#include <cstdlib>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

using myoface::test::AllocCounter;

TEST(AllocCounter, CountsOperatorNew) {
  AllocCounter c;
  auto p = std::make_unique<int[]>(100);
  EXPECT_GE(c.count(), 1u);
  EXPECT_GE(c.bytes(), 400u);
}

TEST(AllocCounter, CountsMallocWhereSupported) {
  if (!myoface::test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  AllocCounter c;
  void* volatile p = std::malloc(64);
  std::free(p);
  EXPECT_EQ(c.count(), 1u);
}

TEST(AllocCounter, ZeroWhenNothingAllocates) {
  std::vector<int> v(10);
  AllocCounter c;
  for (int i = 0; i < 10; ++i) v[i] = i;
  EXPECT_EQ(c.count(), 0u);
}
