// ArenaBytes of the solver binding and the deformer are measured from their own Init
// (Arena::MeasureWorstCase), so they must be exact: Init fits in that many bytes wherever
// the arena starts, fails with kOutOfMemory in one byte fewer at some start, and two
// components placed in one arena fit in the sum of their figures.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "test_rigs.h"
#if defined(MYOFACE_TEST_DEFAULT_RIG)
#include "myoface/runtime/default_rig.h"
#endif

namespace myoface {
namespace {

using InitFn = std::function<Status(const Rig&, Arena*)>;

Status InitBinding(const Rig& rig, Arena* arena) {
  RigSolverBinding b;
  return b.Init(rig, arena);
}
Status InitDeformer(const Rig& rig, Arena* arena) {
  Deformer d;
  return d.Init(rig, arena);
}

unsigned char* At(std::vector<unsigned char>* storage, std::size_t offset) {
  const std::uintptr_t p = reinterpret_cast<std::uintptr_t>(storage->data());
  return storage->data() + ((Arena::kMaxAlign - p % Arena::kMaxAlign) % Arena::kMaxAlign) + offset;
}

// Init in exactly `bytes` at every start address mod 64 succeeds; in `bytes - 1` it fails
// at one start at least, with kOutOfMemory, a message that says what is missing, and the
// arena left as it was.
void ExpectExact(const char* what, const Rig& rig, std::size_t bytes, const InitFn& init) {
  SCOPED_TRACE(what);
  ASSERT_GT(bytes, 0u);
  std::vector<unsigned char> storage(bytes + 2 * Arena::kMaxAlign);
  int failures = 0;
  for (std::size_t offset = 0; offset < Arena::kMaxAlign; ++offset) {
    Arena exact(At(&storage, offset), bytes);
    const Status ok = init(rig, &exact);
    EXPECT_TRUE(ok.ok()) << "offset " << offset << ": " << ok.message();
    Arena short_by_one(At(&storage, offset), bytes - 1);
    const Status st = init(rig, &short_by_one);
    if (st.ok()) continue;
    ++failures;
    EXPECT_EQ(st.code(), StatusCode::kOutOfMemory) << st.message();
    EXPECT_NE(std::strstr(st.message(), "missing"), nullptr) << st.message();
    EXPECT_EQ(short_by_one.used(), 0u) << "a failed Init leaves the arena as it was";
  }
  EXPECT_GT(failures, 0) << bytes << " bytes is more than Init takes at any start address";
}

// At a 64-byte-aligned start, the measuring arena's peak is what a real Init's peak is.
void ExpectMeasuredEqualsReal(const Rig& rig, const InitFn& init) {
  Arena measured = Arena::Measuring(0);
  ASSERT_TRUE(init(rig, &measured).ok());
  std::vector<unsigned char> storage(measured.peak() + 2 * Arena::kMaxAlign);
  Arena real(At(&storage, 0), storage.size() - Arena::kMaxAlign);
  ASSERT_TRUE(init(rig, &real).ok());
  EXPECT_EQ(measured.peak(), real.peak());
  EXPECT_EQ(measured.used(), real.used());
}

void CheckRig(const Rig& rig) {
  const std::size_t nb = RigSolverBinding::ArenaBytes(rig), nd = Deformer::ArenaBytes(rig);
  ExpectExact("binding", rig, nb, InitBinding);
  ExpectExact("deformer", rig, nd, InitDeformer);
  ExpectMeasuredEqualsReal(rig, InitBinding);
  ExpectMeasuredEqualsReal(rig, InitDeformer);
  // One arena for both, as the run loop does: the sum is enough at every start.
  std::vector<unsigned char> storage(nb + nd + 2 * Arena::kMaxAlign);
  for (std::size_t offset = 0; offset < Arena::kMaxAlign; ++offset) {
    Arena both(At(&storage, offset), nb + nd);
    RigSolverBinding binding;
    Deformer deformer;
    ASSERT_TRUE(binding.Init(rig, &both).ok()) << "offset " << offset;
    const Status st = deformer.Init(rig, &both);
    ASSERT_TRUE(st.ok()) << "offset " << offset << ": " << st.message();
  }
}

TEST(ArenaBytes, ExactForTheAllKindsRig) {
  const test::LoadedRig loaded = test::CompileAndLoad(test::MakeAllKindsRig());
  ASSERT_NE(loaded.rig, nullptr);
  CheckRig(*loaded.rig);
}

TEST(ArenaBytes, ExactForASyntheticFaceRigWithAJaw) {
  const test::LoadedRig loaded = test::CompileAndLoad(test::MakeSyntheticFaceRig(12, true));
  ASSERT_NE(loaded.rig, nullptr);
  CheckRig(*loaded.rig);
}

TEST(ArenaBytes, MeasuringLeavesTheComponentUnbound) {
  const test::LoadedRig loaded = test::CompileAndLoad(test::MakeAllKindsRig());
  ASSERT_NE(loaded.rig, nullptr);
  Arena measuring = Arena::Measuring();
  Deformer deformer;
  ASSERT_TRUE(deformer.Init(*loaded.rig, &measuring).ok());
  EXPECT_EQ(deformer.rig(), nullptr);
  std::vector<float> c(static_cast<std::size_t>(loaded.rig->num_muscles()), 0.0f);
  std::vector<float> xyz(std::size_t{loaded.rig->num_vertices()} * 3);
  EXPECT_FALSE(deformer.Deform(c.data(), xyz.data()).ok());
  RigSolverBinding binding;
  const std::size_t before = measuring.used();
  ASSERT_TRUE(binding.Init(*loaded.rig, &measuring).ok());
  EXPECT_GT(measuring.used(), before) << "the binding is measured after the deformer";
  EXPECT_EQ(binding.model().num_points, 0);
}

#if defined(MYOFACE_TEST_DEFAULT_RIG)
TEST(ArenaBytes, ExactForTheDefaultRig) {
  std::size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  std::size_t bytes = 0;
  ASSERT_TRUE(RigArenaBytes(blob, size, &bytes).ok());
  std::vector<unsigned char> buffer(bytes);
  Arena arena(buffer.data(), buffer.size());
  const Rig* rig = nullptr;
  const Status st = LoadRig(blob, size, &arena, &rig);
  ASSERT_TRUE(st.ok()) << st.message();
  CheckRig(*rig);
}
#endif

}  // namespace
}  // namespace myoface
