// Span<T>: views of fixed arrays, their bounds, and the const conversion.
#include "myoface/core/span.h"

#include <gtest/gtest.h>

namespace myoface {
namespace {

TEST(Span, ViewsAnArrayWithItsSizeAndBounds) {
  int a[5] = {1, 2, 3, 4, 5};
  Span<int> s(a);
  EXPECT_EQ(s.size(), 5u);
  EXPECT_FALSE(s.empty());
  int sum = 0;
  for (int v : s) sum += v;
  EXPECT_EQ(sum, 15);
  s[1] = 20;  // a view, not a copy
  EXPECT_EQ(a[1], 20);
  ASSERT_NE(s.at(4), nullptr);
  EXPECT_EQ(*s.at(4), 5);
  EXPECT_EQ(s.at(5), nullptr) << "at() past the end";
}

TEST(Span, SubspansAreClampedToTheView) {
  int a[6] = {0, 1, 2, 3, 4, 5};
  const Span<int> s(a);
  EXPECT_EQ(s.subspan(2, 3).size(), 3u);
  EXPECT_EQ(s.subspan(2, 3)[0], 2);
  EXPECT_EQ(s.subspan(4, 100).size(), 2u);
  EXPECT_EQ(s.subspan(9, 1).size(), 0u);
  EXPECT_TRUE(s.subspan(6, 1).empty());
}

TEST(Span, ConvertsToConstAndTreatsNullAsEmpty) {
  int a[3] = {7, 8, 9};
  Span<int> s(a);
  Span<const int> c = s;
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(c[2], 9);
  Span<int> null_span(nullptr, 4);
  EXPECT_TRUE(null_span.empty()) << "a null pointer with a count is an empty span";
  Span<int> zero(a, 0);
  EXPECT_EQ(zero.data(), nullptr);
  EXPECT_EQ(zero.begin(), zero.end());
}

}  // namespace
}  // namespace myoface
