// Arena: bump allocation at any buffer address, the failure message, and the measuring
// arena, which must move exactly as a real arena would at the same address.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "myoface/runtime/arena.h"

namespace myoface {
namespace {

struct Step {
  std::size_t bytes, align;
};
// Sizes and alignments that exercise padding: odd sizes, every power of two up to 64.
const Step kSteps[] = {{3, 1}, {5, 4}, {1, 16}, {7, 8}, {0, 2}, {9, 64}, {12, 4}, {1, 32}, {2, 2}};

// A buffer whose start is `offset` bytes past a 64-byte boundary.
unsigned char* At(std::vector<unsigned char>* storage, std::size_t offset) {
  const std::uintptr_t p = reinterpret_cast<std::uintptr_t>(storage->data());
  return storage->data() + ((Arena::kMaxAlign - p % Arena::kMaxAlign) % Arena::kMaxAlign) + offset;
}

TEST(Arena, MeasuringArenaMovesLikeARealArenaAtEveryAddress) {
  std::vector<unsigned char> storage(4096);
  for (std::size_t offset = 0; offset < Arena::kMaxAlign; ++offset) {
    Arena real(At(&storage, offset), 1024);
    Arena measured = Arena::Measuring(offset);
    EXPECT_TRUE(measured.measuring());
    EXPECT_FALSE(real.measuring());
    for (const Step& s : kSteps) {
      void* p = nullptr;
      void* q = reinterpret_cast<void*>(1);
      ASSERT_TRUE(real.Allocate(s.bytes, s.align, &p).ok());
      ASSERT_TRUE(measured.Allocate(s.bytes, s.align, &q).ok());
      EXPECT_EQ(q, nullptr) << "a measuring arena hands out null";
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % s.align, 0u);
      ASSERT_EQ(measured.used(), real.used())
          << "offset " << offset << ", " << s.bytes << " bytes align " << s.align;
    }
    EXPECT_EQ(measured.peak(), real.peak());
    EXPECT_EQ(measured.largest_align(), 64u);
    EXPECT_EQ(real.largest_align(), 64u);
  }
}

TEST(Arena, MeasuringTypedAllocationTouchesNothing) {
  Arena measured = Arena::Measuring();
  double* d = reinterpret_cast<double*>(8);
  ASSERT_TRUE(measured.AllocateArray(1000, &d).ok());  // would crash if it zero-filled null
  EXPECT_EQ(d, nullptr);
  EXPECT_EQ(measured.used(), 1000 * sizeof(double));
  EXPECT_EQ(measured.largest_align(), alignof(double));
}

TEST(Arena, FailureSaysAskedFreeAndMissingAndChangesNothing) {
  alignas(64) unsigned char buf[64];
  Arena a(buf, sizeof buf);
  void* p = nullptr;
  ASSERT_TRUE(a.Allocate(60, 4, &p).ok());
  const Status st = a.Allocate(8, 4, &p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_STREQ(st.message(), "arena: asked 8 bytes (align 4), free 4 of 64, missing 4");
  EXPECT_EQ(p, nullptr);
  EXPECT_EQ(a.used(), 60u);
}

// A made-up component: allocations whose padding depends on where the arena starts.
Status ThreeArrays(Arena* arena) {
  void* p = nullptr;
  MYOFACE_RETURN_IF_ERROR(arena->Allocate(6, 2, &p));
  MYOFACE_RETURN_IF_ERROR(arena->Allocate(20, 16, &p));
  return arena->Allocate(1, 4, &p);
}

TEST(Arena, MeasureWorstCaseIsEnoughEverywhereAndOneByteLessFailsSomewhere) {
  const std::size_t n = Arena::MeasureWorstCase(ThreeArrays);
  std::vector<unsigned char> storage(4096);
  bool some_fail = false;
  for (std::size_t offset = 0; offset < Arena::kMaxAlign; ++offset) {
    Arena exact(At(&storage, offset), n);
    EXPECT_TRUE(ThreeArrays(&exact).ok()) << "offset " << offset;
    Arena short_by_one(At(&storage, offset), n - 1);
    some_fail |= !ThreeArrays(&short_by_one).ok();
  }
  EXPECT_TRUE(some_fail) << n << " bytes is more than the worst case needs";
  // By hand, the worst start is 11 past a 16-byte boundary: the first array pads 1 and
  // ends at 7 (address 18), the second pads to 21 (address 32) and ends at 41 (address
  // 52), the third needs no padding and ends at 42. At a 16-byte boundary it is 37.
  EXPECT_EQ(n, 42u);
  Arena aligned = Arena::Measuring(0);
  ASSERT_TRUE(ThreeArrays(&aligned).ok());
  EXPECT_EQ(aligned.peak(), 37u);
}

}  // namespace
}  // namespace myoface
