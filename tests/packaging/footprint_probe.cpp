// myoface-footprint-probe: memory footprint of the runtime path for the compiled-in
// default rig, measured on whatever ABI it is built for (tools/footprint.sh runs the
// aarch64 build under qemu-aarch64).
//
// It does what `myoface run` does at init — load the default rig blob into an arena, bind
// the solver model and the deformer in a second arena, allocate the deformed-vertex buffer,
// initialise the solver — while the test allocation counter (tests/common) counts every
// heap allocation and byte, then solves and deforms a sequence of synthetic frames (the
// rig's own feature points moved through its expressions, projected to a 640x480 image)
// and counts the allocations made per frame.
//
// Prints `key value` lines for the script to parse. Exit status 1 if init fails or if any
// frame allocated (the runtime path's contract), so CTest runs it as a test too.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "alloc_counter.h"
#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/solver_config.h"

namespace {

using myoface::Status;

int Fail(const char* what, const Status& st) {
  std::fprintf(stderr, "footprint-probe: %s: %s\n", what, st.message());
  return 1;
}

// Everything init creates, kept alive together while frames run.
struct Runtime {
  std::vector<unsigned char> rig_bytes;
  std::unique_ptr<myoface::Arena> rig_arena;
  const myoface::Rig* rig = nullptr;
  std::vector<unsigned char> work_bytes;
  std::unique_ptr<myoface::Arena> work_arena;
  myoface::RigSolverBinding binding;
  myoface::Deformer deformer;
  myoface::ContractionSolver solver;
  std::vector<float> deformed;
};

// Projects the model's feature points at contractions c into *lm: weak perspective,
// face about 240 px tall, centred in a 640x480 frame, y down.
void MakeFrame(const Runtime& rt, const float* c, float scale, float cx, float cy,
               std::vector<float>* xyz, myoface::Landmarks* lm) {
  const myoface::SolverModel& m = rt.binding.model();
  rt.binding.Evaluate(c, xyz->data(), nullptr);
  lm->count = 68;
  for (int i = 0; i < 68; ++i) {
    lm->x_px[i] = NAN;
    lm->y_px[i] = NAN;
    lm->confidence[i] = 0;
  }
  for (int k = 0; k < m.num_points; ++k) {
    int ib = m.landmark_index[k];
    if (ib < 0 || ib >= 68) continue;
    lm->x_px[ib] = cx + scale * (*xyz)[static_cast<std::size_t>(k) * 3 + 0];
    lm->y_px[ib] = cy - scale * (*xyz)[static_cast<std::size_t>(k) * 3 + 1];
    lm->confidence[ib] = 1;
  }
  lm->success = true;
  lm->tracked = true;
  lm->image_width = 640;
  lm->image_height = 480;
}

}  // namespace

int main() {
  const int kFrames = 120;
  Runtime rt;
  uint64_t init_allocs = 0, init_bytes = 0;
  std::size_t rig_arena_bytes = 0, work_arena_bytes = 0, blob_size = 0;
  {
    myoface::test::AllocCounter init;
    const uint8_t* blob = myoface::DefaultRigBlob(&blob_size);
    Status st = myoface::RigArenaBytes(blob, blob_size, &rig_arena_bytes);
    if (!st.ok()) return Fail("default rig", st);
    rt.rig_bytes.assign(rig_arena_bytes, 0);
    rt.rig_arena = std::make_unique<myoface::Arena>(rt.rig_bytes.data(), rt.rig_bytes.size());
    st = myoface::LoadRig(blob, blob_size, rt.rig_arena.get(), &rt.rig);
    if (!st.ok()) return Fail("load default rig", st);

    // Both components in one arena: the sum of their measured sizes is exact and enough
    // wherever the buffer starts (Arena::MeasureWorstCase), so no slack is added.
    work_arena_bytes =
        myoface::RigSolverBinding::ArenaBytes(*rt.rig) + myoface::Deformer::ArenaBytes(*rt.rig);
    rt.work_bytes.assign(work_arena_bytes, 0);
    rt.work_arena = std::make_unique<myoface::Arena>(rt.work_bytes.data(), rt.work_bytes.size());
    st = rt.binding.Init(*rt.rig, rt.work_arena.get());
    if (!st.ok()) return Fail("solver binding", st);
    st = rt.deformer.Init(*rt.rig, rt.work_arena.get());
    if (!st.ok()) return Fail("deformer", st);
    rt.deformed.assign(static_cast<std::size_t>(rt.rig->num_vertices()) * 3, 0.0f);
    myoface::SolverConfig config;
    st = rt.solver.Init(rt.binding.model(), config);
    if (!st.ok()) return Fail("solver", st);
    init_allocs = init.count();
    init_bytes = init.bytes();
  }

  // Synthetic frames: blend from neutral into each expression and back.
  const myoface::SolverModel& m = rt.binding.model();
  const int M = m.num_muscles;
  std::vector<float> c(static_cast<std::size_t>(M), 0.0f);
  std::vector<float> xyz(static_cast<std::size_t>(m.num_points) * 3, 0.0f);
  float lo_x = 1e30f, hi_x = -1e30f, lo_y = 1e30f, hi_y = -1e30f;
  for (int k = 0; k < m.num_points; ++k) {
    lo_x = std::fmin(lo_x, m.neutral_xyz[k * 3]);
    hi_x = std::fmax(hi_x, m.neutral_xyz[k * 3]);
    lo_y = std::fmin(lo_y, m.neutral_xyz[k * 3 + 1]);
    hi_y = std::fmax(hi_y, m.neutral_xyz[k * 3 + 1]);
  }
  float extent = std::fmax(hi_y - lo_y, hi_x - lo_x);
  float scale = extent > 0 ? 240.0f / extent : 1.0f;
  float cx = 320.0f - scale * 0.5f * (lo_x + hi_x);
  float cy = 240.0f + scale * 0.5f * (lo_y + hi_y);
  std::vector<myoface::Landmarks> frames(static_cast<std::size_t>(kFrames));
  for (int f = 0; f < kFrames; ++f) {
    int e = m.num_expressions > 0 ? (f / 20) % m.num_expressions : -1;
    float w = 0.5f - 0.5f * std::cos(static_cast<float>(f % 20) * 3.14159265f / 10.0f);
    for (int j = 0; j < M; ++j)
      c[static_cast<std::size_t>(j)] =
          e >= 0 ? w * m.expression_c[static_cast<std::size_t>(e) * M + j] : 0.0f;
    MakeFrame(rt, c.data(), scale, cx, cy, &xyz, &frames[static_cast<std::size_t>(f)]);
    frames[static_cast<std::size_t>(f)].frame = static_cast<uint64_t>(f);
    frames[static_cast<std::size_t>(f)].time_s = f / 30.0;
  }

  // The per-frame runtime path: solve, then deform the whole mesh.
  myoface::FaceState state;
  uint64_t frame_allocs = 0;
  int valid = 0;
  {
    myoface::test::AllocCounter per_frame;
    for (int f = 0; f < kFrames; ++f) {
      Status st = rt.solver.Solve(frames[static_cast<std::size_t>(f)], &state);
      if (!st.ok()) return Fail("solve", st);
      if (state.valid) ++valid;
      st = rt.deformer.Deform(state.contraction, rt.deformed.data());
      if (!st.ok()) return Fail("deform", st);
    }
    frame_allocs = per_frame.count();
  }

  std::printf("rig_source %s\n", myoface::DefaultRigSourceName());
  std::printf("rig_vertices %u\n", rt.rig->num_vertices());
  std::printf("rig_muscles %d\n", rt.rig->num_muscles());
  std::printf("rig_feature_points %d\n", rt.rig->num_feature_points());
  std::printf("rig_blob_bytes %zu\n", blob_size);
  std::printf("rig_arena_bytes %zu\n", rig_arena_bytes);
  std::printf("work_arena_bytes %zu\n", work_arena_bytes);
  std::printf("arena_bytes_total %zu\n", rig_arena_bytes + work_arena_bytes);
  std::printf("deformed_buffer_bytes %zu\n", rt.deformed.size() * sizeof(float));
  std::printf("solver_object_bytes %zu\n", sizeof(myoface::ContractionSolver));
  std::printf("init_heap_allocations %llu\n", static_cast<unsigned long long>(init_allocs));
  std::printf("init_heap_bytes %llu\n", static_cast<unsigned long long>(init_bytes));
  std::printf("counts_malloc %d\n", myoface::test::CountsMalloc() ? 1 : 0);
  std::printf("frames %d\n", kFrames);
  std::printf("frames_valid %d\n", valid);
  std::printf("frame_heap_allocations %llu\n", static_cast<unsigned long long>(frame_allocs));
  if (valid == 0) {
    std::fprintf(stderr, "footprint-probe: no frame solved valid; the synthetic input is wrong\n");
    return 1;
  }
  if (frame_allocs != 0) {
    std::fprintf(stderr, "footprint-probe: the runtime path allocated %llu times in %d frames\n",
                 static_cast<unsigned long long>(frame_allocs), kFrames);
    return 1;
  }
  return 0;
}
