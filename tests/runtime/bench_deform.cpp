// Deformation speed: precomputed influence tables vs evaluating every muscle kernel per
// frame (what the original Parke–Waters program did), on a synthetic 2025-vertex,
// 30-muscle rig, the compiled-in default rig and, when the importer is built and the data
// is present, the Waters face.
//
//   build-core/tests/runtime/bench_deform --benchmark_min_time=0.2
// No row computes normals except BM_Synthetic_TablesNormals: the tables and the direct
// baseline are compared on positions alone.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "test_rigs.h"
#if defined(MYOFACE_BENCH_WATERS)
#include "myoface/rigc/waters_import.h"
#endif
#if defined(MYOFACE_BENCH_DEFAULT_RIG)
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/rig_loader.h"
#endif

namespace myoface {
namespace {

struct Setup {
  test::LoadedRig loaded;
  std::vector<unsigned char> scratch;
  std::unique_ptr<Arena> arena;
  Deformer deformer;
  RigSolverBinding binding;
  std::vector<float> c, xyz, normals;
  bool ok = false;
};

// Finishes a Setup whose rig is loaded: deformer, binding, buffers, contractions.
std::unique_ptr<Setup> Finish(std::unique_ptr<Setup> s);

std::unique_ptr<Setup> Make(const RigSource& src) {
  auto s = std::make_unique<Setup>();
  s->loaded = test::CompileAndLoad(src);
  return Finish(std::move(s));
}

std::unique_ptr<Setup> Finish(std::unique_ptr<Setup> s) {
  if (!s->loaded.rig) return s;
  const Rig& rig = *s->loaded.rig;
  s->scratch.resize(Deformer::ArenaBytes(rig) + RigSolverBinding::ArenaBytes(rig));
  s->arena = std::make_unique<Arena>(s->scratch.data(), s->scratch.size());
  if (!s->deformer.Init(rig, s->arena.get()).ok() || !s->binding.Init(rig, s->arena.get()).ok())
    return s;
  // Every muscle active (no zero-skipping shortcut in the figures).
  s->c.resize(rig.num_muscles());
  for (int i = 0; i < rig.num_muscles(); ++i) s->c[i] = 0.3f + 0.02f * static_cast<float>(i % 10);
  s->xyz.resize(rig.num_vertices() * 3);
  s->normals.resize(rig.num_vertices() * 3);
  s->ok = true;
  return s;
}

Setup* Synthetic(bool jaw) {
  static std::unique_ptr<Setup> plain = Make(test::MakeSyntheticFaceRig(30, false));
  static std::unique_ptr<Setup> with_jaw = Make(test::MakeSyntheticFaceRig(29, true));
  return jaw ? with_jaw.get() : plain.get();
}

#if defined(MYOFACE_BENCH_WATERS)
Setup* Waters() {
  static std::unique_ptr<Setup> s = [] {
    RigSource src;
    const Status st = rigc::ImportWaters(MYOFACE_WATERS_DIR, &src);
    if (!st.ok()) return std::make_unique<Setup>();
    return Make(src);
  }();
  return s.get();
}
#else
Setup* Waters() {
  static Setup none;
  return &none;
}
#endif

#if defined(MYOFACE_BENCH_DEFAULT_RIG)
// The rig compiled into the library (models/default/rig.json when present).
Setup* DefaultRig() {
  static std::unique_ptr<Setup> s = [] {
    auto d = std::make_unique<Setup>();
    std::size_t size = 0;
    const uint8_t* blob = DefaultRigBlob(&size);
    d->loaded.blob.assign(blob, blob + size);
    std::size_t bytes = 0;
    if (!RigArenaBytes(blob, size, &bytes).ok()) return d;
    d->loaded.arena_buffer.resize(bytes);
    d->loaded.arena = std::make_unique<Arena>(d->loaded.arena_buffer.data(), bytes);
    if (!LoadRig(d->loaded.blob.data(), size, d->loaded.arena.get(), &d->loaded.rig).ok())
      d->loaded.rig = nullptr;
    return Finish(std::move(d));
  }();
  return s.get();
}
#else
Setup* DefaultRig() {
  static Setup none;
  return &none;
}
#endif

void Run(benchmark::State& state, Setup* s, DeformMode mode, bool normals) {
  if (!s->ok) {
    state.SkipWithError("rig not available (Waters data or importer absent)");
    return;
  }
  s->deformer.set_mode(mode);
  for (auto _ : state) {
    (void)s->deformer.Deform(s->c.data(), s->xyz.data(), normals ? s->normals.data() : nullptr);
    benchmark::DoNotOptimize(s->xyz.data());
    benchmark::ClobberMemory();
  }
  const Rig& rig = *s->loaded.rig;
  state.counters["vertices"] = rig.num_vertices();
  state.counters["muscles"] = rig.num_muscles();
  state.counters["entries"] = rig.num_influence_entries();
  state.counters["blob_bytes"] = static_cast<double>(s->loaded.blob.size());
  state.counters["rig_arena_bytes"] = static_cast<double>(rig.arena_bytes());
  state.counters["deformer_arena_bytes"] = static_cast<double>(Deformer::ArenaBytes(rig));
}

// The default-rig Tables figure split in two: only the rotation muscles active (the five
// lid and jaw rotations after a copy of x0), and only the displacement muscles.
void RunDefaultPart(benchmark::State& state, bool rotations) {
  Setup* s = DefaultRig();
  if (!s->ok) return state.SkipWithError("rig not available");
  const Rig& rig = *s->loaded.rig;
  std::vector<float> c = s->c;
  for (int i = 0; i < rig.num_muscles(); ++i)
    if ((rig.muscle(i).params.kind == MuscleKind::kRotation) != rotations) c[i] = 0.0f;
  s->deformer.set_mode(DeformMode::kTables);
  for (auto _ : state) {
    (void)s->deformer.Deform(c.data(), s->xyz.data());
    benchmark::DoNotOptimize(s->xyz.data());
    benchmark::ClobberMemory();
  }
}
void BM_Default_TablesRotationsOnly(benchmark::State& st) { RunDefaultPart(st, true); }
void BM_Default_TablesLinearOnly(benchmark::State& st) { RunDefaultPart(st, false); }

// Not a speed figure: how far the runtime's linear model (tables) is from the original
// program's sequential one, per Waters expression (docs/deformation.md quotes these).
void BM_Waters_ModeDifference(benchmark::State& state) {
  Setup* s = Waters();
  if (!s->ok) return state.SkipWithError("rig not available (Waters data or importer absent)");
  const Rig& rig = *s->loaded.rig;
  const int e = static_cast<int>(state.range(0));
  if (e >= rig.num_expressions()) return state.SkipWithError("no such expression");
  std::vector<float> seq(s->xyz.size());
  for (auto _ : state) {
    s->deformer.set_mode(DeformMode::kTables);
    (void)s->deformer.Deform(rig.expression_contractions(e), s->xyz.data());
    s->deformer.set_mode(DeformMode::kSequential);
    (void)s->deformer.Deform(rig.expression_contractions(e), seq.data());
  }
  double max_diff = 0, max_disp = 0;
  for (uint32_t v = 0; v < rig.num_vertices(); ++v) {
    double dd = 0, dm = 0;
    for (int a = 0; a < 3; ++a) {
      dd += std::pow(double(s->xyz[3 * v + a]) - rig.neutral_xyz()[3 * v + a], 2);
      dm += std::pow(double(s->xyz[3 * v + a]) - seq[3 * v + a], 2);
    }
    max_disp = std::max(max_disp, std::sqrt(dd));
    max_diff = std::max(max_diff, std::sqrt(dm));
  }
  state.SetLabel(rig.expression(e).name);
  state.counters["max_tables_minus_sequential"] = max_diff;
  state.counters["max_displacement"] = max_disp;
}

void BM_Synthetic_Tables(benchmark::State& st) {
  Run(st, Synthetic(false), DeformMode::kTables, false);
}
void BM_Synthetic_Direct(benchmark::State& st) {
  Run(st, Synthetic(false), DeformMode::kDirect, false);
}
void BM_Synthetic_Sequential(benchmark::State& st) {
  Run(st, Synthetic(false), DeformMode::kSequential, false);
}
void BM_Synthetic_TablesNormals(benchmark::State& st) {
  Run(st, Synthetic(false), DeformMode::kTables, true);
}
void BM_SyntheticJaw_Tables(benchmark::State& st) {
  Run(st, Synthetic(true), DeformMode::kTables, false);
}
void BM_SyntheticJaw_Direct(benchmark::State& st) {
  Run(st, Synthetic(true), DeformMode::kDirect, false);
}
void BM_Default_Tables(benchmark::State& st) { Run(st, DefaultRig(), DeformMode::kTables, false); }
void BM_Default_Direct(benchmark::State& st) { Run(st, DefaultRig(), DeformMode::kDirect, false); }
void BM_Default_Sequential(benchmark::State& st) {
  Run(st, DefaultRig(), DeformMode::kSequential, false);
}
void BM_Waters_Tables(benchmark::State& st) { Run(st, Waters(), DeformMode::kTables, false); }
void BM_Waters_Direct(benchmark::State& st) { Run(st, Waters(), DeformMode::kDirect, false); }
void BM_Waters_Sequential(benchmark::State& st) {
  Run(st, Waters(), DeformMode::kSequential, false);
}

// The solver's per-iteration cost: 68 feature points, positions + Jacobian.
void BM_Synthetic_FeatureJacobian(benchmark::State& state) {
  Setup* s = Synthetic(true);
  if (!s->ok) return state.SkipWithError("rig not available");
  const SolverModel& m = s->binding.model();
  std::vector<float> xyz(m.num_points * 3), J(m.num_points * 3 * m.num_muscles);
  for (auto _ : state) {
    m.evaluate(m.evaluate_ctx, s->c.data(), xyz.data(), J.data());
    benchmark::DoNotOptimize(J.data());
  }
}

BENCHMARK(BM_Synthetic_Tables);
BENCHMARK(BM_Synthetic_Direct);
BENCHMARK(BM_Synthetic_Sequential);
BENCHMARK(BM_Synthetic_TablesNormals);
BENCHMARK(BM_SyntheticJaw_Tables);
BENCHMARK(BM_SyntheticJaw_Direct);
BENCHMARK(BM_Default_Tables);
BENCHMARK(BM_Default_Direct);
BENCHMARK(BM_Default_Sequential);
BENCHMARK(BM_Default_TablesRotationsOnly);
BENCHMARK(BM_Default_TablesLinearOnly);
BENCHMARK(BM_Waters_Tables);
BENCHMARK(BM_Waters_Direct);
BENCHMARK(BM_Waters_Sequential);
BENCHMARK(BM_Synthetic_FeatureJacobian);
BENCHMARK(BM_Waters_ModeDifference)->DenseRange(0, 5)->Iterations(1);

}  // namespace
}  // namespace myoface

BENCHMARK_MAIN();
