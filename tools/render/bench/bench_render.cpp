// Software rasteriser speed (tools/render) on the compiled-in default rig: one 512x512
// frame of the neutral face, shaded (Lambert + Gouraud), with and without the wireframe,
// flat colour, and the whole RenderRig call `myoface render` makes (pose + colours + draw);
// and the per-frame pupil search of both eyes (PupilLocator) on such a rendered face.
//
//   cmake --build build-perf2 -j2 --target bench_render
//   build-perf2/tools/render/bench_render --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "myoface/render/rasterizer.h"
#include "myoface/render/rig_render.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/pupil_locator.h"
#include "myoface/runtime/rig_loader.h"

namespace myoface::render {
namespace {

struct DefaultRig {
  std::vector<unsigned char> arena_buffer;
  std::unique_ptr<Arena> arena;
  const Rig* rig = nullptr;
  std::vector<float> colors;
};

// The default rig loaded once (rig null if it does not load).
const DefaultRig& Loaded() {
  static const std::unique_ptr<DefaultRig> d = [] {
    auto r = std::make_unique<DefaultRig>();
    std::size_t size = 0, bytes = 0;
    const uint8_t* blob = DefaultRigBlob(&size);
    if (!RigArenaBytes(blob, size, &bytes).ok()) return r;
    r->arena_buffer.resize(bytes);
    r->arena = std::make_unique<Arena>(r->arena_buffer.data(), bytes);
    if (!LoadRig(blob, size, r->arena.get(), &r->rig).ok()) r->rig = nullptr;
    if (r->rig) r->colors = RigVertexColors(*r->rig);
    return r;
  }();
  return *d;
}

void Draw(benchmark::State& state, bool shading, bool wireframe) {
  const DefaultRig& d = Loaded();
  if (d.rig == nullptr) return state.SkipWithError("default rig not available");
  const Rig& rig = *d.rig;
  const int side = static_cast<int>(state.range(0));
  RgbImage image;
  image.Reset(side, side, {255, 255, 255});
  const View view = FitView(rig.neutral_xyz(), rig.num_vertices(), side, side, 0, 0);
  ShadeOptions opt;
  opt.shading = shading;
  opt.wireframe = wireframe;
  Rasterizer r;
  for (auto _ : state) {
    const Status st = r.DrawMesh(rig.neutral_xyz(), rig.num_vertices(), rig.triangles(),
                                 rig.num_triangles(), d.colors.data(), view, opt, &image);
    if (!st.ok()) return state.SkipWithError(st.message());
    benchmark::DoNotOptimize(image.rgb.data());
    benchmark::ClobberMemory();
  }
  uint64_t covered = 0;
  for (float z : r.depth()) covered += z > -1e30f ? 1 : 0;
  state.counters["triangles"] = rig.num_triangles();
  state.counters["covered_pixels"] = static_cast<double>(covered);
}

void BM_DrawMesh_Shaded(benchmark::State& st) { Draw(st, true, false); }
void BM_DrawMesh_ShadedWireframe(benchmark::State& st) { Draw(st, true, true); }
void BM_DrawMesh_Flat(benchmark::State& st) { Draw(st, false, false); }

// What `myoface render` does per image: Deformer init + pose, vertex colours, fit, draw.
void BM_RenderRig_Expression(benchmark::State& state) {
  const DefaultRig& d = Loaded();
  if (d.rig == nullptr) return state.SkipWithError("default rig not available");
  const Rig& rig = *d.rig;
  const int e = rig.num_expressions() > 0 ? 0 : -1;
  const float* c = e >= 0 ? rig.expression_contractions(e) : nullptr;
  RigRenderOptions opt;
  opt.width = opt.height = static_cast<int>(state.range(0));
  RgbImage image;
  for (auto _ : state) {
    const Status st = RenderRig(rig, c, opt, &image);
    if (!st.ok()) return state.SkipWithError(st.message());
    benchmark::DoNotOptimize(image.rgb.data());
  }
  if (e >= 0) state.SetLabel(rig.expression(e).name);
}

// PupilLocator::Locate on both eyes of the default rig rendered `side` pixels square with
// the eyes turned (10, -5) deg and the head at yaw 15: the run loop's per-frame pupil cost.
void BM_PupilLocator_BothEyes(benchmark::State& state) {
  const DefaultRig& d = Loaded();
  if (d.rig == nullptr) return state.SkipWithError("default rig not available");
  const Rig& rig = *d.rig;
  RigRenderOptions opt;
  opt.width = opt.height = static_cast<int>(state.range(0));
  opt.yaw_deg = 15;
  opt.gaze_yaw_deg = 10;
  opt.gaze_pitch_deg = -5;
  RgbImage image;
  Status st = RenderRig(rig, nullptr, opt, &image);
  if (!st.ok()) return state.SkipWithError(st.message());
  std::vector<uint8_t> gray(image.rgb.size() / 3);
  for (std::size_t i = 0; i < gray.size(); ++i) gray[i] = image.rgb[3 * i + 1];
  GrayView view;
  view.data = gray.data();
  view.width = image.width;
  view.height = image.height;
  view.stride_bytes = image.width;
  const View v = FitView(rig.neutral_xyz(), rig.num_vertices(), opt.width, opt.height, opt.yaw_deg,
                         0, opt.fill);
  auto lm = std::make_unique<Landmarks>();
  lm->count = 68;
  lm->success = true;
  for (int k = 0; k < rig.num_feature_points(); ++k) {
    const RigFeaturePoint& f = rig.feature_point(k);
    if (f.ibug < 0 || f.ibug >= 68) continue;
    const auto p = v.Project(rig.neutral_xyz() + 3 * static_cast<std::size_t>(f.vertex));
    lm->x_px[f.ibug] = static_cast<float>(p[0] - 0.5);
    lm->y_px[f.ibug] = static_cast<float>(p[1] - 0.5);
    lm->confidence[f.ibug] = 1.0f;
  }
  auto locator = std::make_unique<PupilLocator>();
  for (auto _ : state) {
    locator->Locate(view, lm.get());
    benchmark::DoNotOptimize(lm->pupil_x_px);
  }
  state.counters["found"] = lm->pupil_found[0] + lm->pupil_found[1];
  state.counters["eye_width_px"] =
      std::hypot(lm->x_px[45] - lm->x_px[42], lm->y_px[45] - lm->y_px[42]);
}

BENCHMARK(BM_DrawMesh_Shaded)->Arg(512)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DrawMesh_ShadedWireframe)->Arg(512)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DrawMesh_Flat)->Arg(512)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderRig_Expression)->Arg(512)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PupilLocator_BothEyes)->Arg(512)->Arg(1024)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace myoface::render

BENCHMARK_MAIN();
