// bench_solver: per-frame cost of the solver on the synthetic face (68 landmarks, 31
// muscles incl. one rotation kind) and on the default rig (when the runtime is built), and the
// contraction step alone done two ways: the fixed-size normal equations + exact active-set QP used
// by the solver, and a generic Eigen::MatrixXf + ColPivHouseholderQR + clamp. Allocations per
// iteration are counted.
#include <algorithm>
#include <memory>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Dense>

#include "alloc_counter.h"
#ifdef MYOFACE_BENCH_DEFAULT_RIG
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#endif
#include "box_qp.h"
#include "myoface/solver/contraction_solver.h"
#include "solver_test_frames.h"
#include "synthetic_face.h"

#include <cstdio>
#include <cstdlib>

namespace {
// A benchmark whose set-up failed measures nothing: stop with the reason.
void Must(const myoface::Status& st) {
  if (!st.ok()) {
    std::fprintf(stderr, "benchmark set-up failed: %s\n", st.message());
    std::abort();
  }
}
}  // namespace

namespace myoface {
namespace {

using test::SyntheticFace;
constexpr int kFrames = 64;
constexpr int kM = SyntheticFace::kMuscles;

// A smooth sequence: a slowly changing expression and head turn, 0.5 px noise.
std::unique_ptr<Landmarks[]> MakeSequence(const SyntheticFace& face) {
  auto frames = std::make_unique<Landmarks[]>(kFrames);
  std::mt19937 rng(17);
  for (int f = 0; f < kFrames; ++f) {
    float c[kM] = {};
    const float phase = f / static_cast<float>(kFrames);
    c[0] = 0.6f * phase;
    c[3] = 0.3f;
    c[11] = 0.5f * (1 - phase);
    c[SyntheticFace::kJaw] = 0.3f * phase;
    test::TruePose pose;
    pose.yaw_deg = -15.0f + 30.0f * phase;
    pose.pitch_deg = 5.0f;
    test::RenderFace(face, c, pose, nullptr, 0.5f, &rng, &frames[f]);
    frames[f].time_s = f / 30.0;
  }
  return frames;
}

// Times Solve() over the kFrames-frame sequence, cycling with 30 fps timestamps that keep
// increasing, and reports allocations, the last frame's validity and the Gauss-Newton and
// QP iterations per frame.
void TimeSequence(benchmark::State& state, ContractionSolver* solver, Landmarks* frames) {
  auto out = std::make_unique<FaceState>();
  int f = 0;
  double t = 0;
  double iterations = 0, qp_iterations = 0;
  test::AllocCounter counter;
  for (auto _ : state) {
    Landmarks& lm = frames[f];
    lm.time_s = t;
    t += 1.0 / 30;
    Must(solver->Solve(lm, out.get()));
    iterations += solver->last_stats().iterations;
    qp_iterations += solver->last_stats().qp_iterations;
    benchmark::DoNotOptimize(out->contraction[0]);
    f = (f + 1) % kFrames;
  }
  state.counters["allocs_per_frame"] =
      benchmark::Counter(static_cast<double>(counter.count()) / state.iterations());
  state.counters["valid"] = out->valid ? 1 : 0;
  state.counters["gn_iters"] = iterations / state.iterations();
  state.counters["qp_iters"] = qp_iterations / state.iterations();
}

void SolveFrames(benchmark::State& state, SolverMethod method, bool smoothing) {
  SyntheticFace face;
  SolverConfig config;
  config.method = method;
  config.smoothing.enabled = smoothing;
  ContractionSolver solver;
  if (!solver.Init(face.model(), config).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  TimeSequence(state, &solver, MakeSequence(face).get());
}

#ifdef MYOFACE_BENCH_DEFAULT_RIG
// The same on the compiled-in default rig through the runtime's RigSolverBinding (what
// `myoface run` solves): a smooth 64-frame sequence made from the rig itself -- a smile
// building up, the jaw opening, the head turning -- projected at ~200 px, 0.5 px noise.
struct DefaultRigModel {
  std::vector<unsigned char> rig_buffer, binding_buffer;
  std::unique_ptr<Arena> rig_arena, binding_arena;
  const Rig* rig = nullptr;
  RigSolverBinding binding;
  bool Load() {
    size_t size = 0, rig_bytes = 0;
    const uint8_t* blob = DefaultRigBlob(&size);
    if (!RigArenaBytes(blob, size, &rig_bytes).ok()) return false;
    rig_buffer.assign(rig_bytes + 64, 0);
    rig_arena = std::make_unique<Arena>(rig_buffer.data(), rig_buffer.size());
    if (!LoadRig(blob, size, rig_arena.get(), &rig).ok()) return false;
    binding_buffer.assign(RigSolverBinding::ArenaBytes(*rig), 0);
    binding_arena = std::make_unique<Arena>(binding_buffer.data(), binding_buffer.size());
    return binding.Init(*rig, binding_arena.get()).ok();
  }
};

std::unique_ptr<Landmarks[]> MakeDefaultRigSequence(const SolverModel& model, const Rig& rig) {
  auto frames = std::make_unique<Landmarks[]>(kFrames);
  std::mt19937 rng(23);
  std::normal_distribution<float> gauss(0.0f, 0.5f);
  const int M = model.num_muscles, L = model.num_points;
  const int happy = rig.FindExpression("happiness");
  std::vector<float> c(M), xyz(3 * L);
  // Face width of the neutral landmarks -> ~200 px.
  float xmin = 1e30f, xmax = -1e30f;
  for (int k = 0; k < L; ++k) {
    xmin = std::min(xmin, model.neutral_xyz[3 * k]);
    xmax = std::max(xmax, model.neutral_xyz[3 * k]);
  }
  const float scale = 200.0f / (xmax - xmin);
  for (int f = 0; f < kFrames; ++f) {
    const float phase = f / static_cast<float>(kFrames);
    for (int m = 0; m < M; ++m) {
      c[m] = happy >= 0 ? phase * rig.expression_contractions(happy)[m] : 0.0f;
      c[m] = std::max(model.lo[m], std::min(model.hi[m], c[m]));
    }
    if (model.jaw_open_muscle >= 0)
      c[model.jaw_open_muscle] = 0.3f * phase * model.hi[model.jaw_open_muscle];
    model.evaluate(model.evaluate_ctx, c.data(), xyz.data(), nullptr);
    test::TruePose pose;
    pose.yaw_deg = -15.0f + 30.0f * phase;
    pose.pitch_deg = 5.0f;
    const Eigen::Matrix3f R = test::RotationOf(pose);
    Landmarks& lm = frames[f];
    lm.count = 68;
    lm.success = true;
    for (int i = 0; i < 68; ++i) lm.confidence[i] = 0.0f;
    for (int k = 0; k < L; ++k) {
      const int li = model.landmark_index[k];
      if (li < 0 || li >= 68) continue;
      const Eigen::Vector3f Y = R * Eigen::Vector3f(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
      lm.x_px[li] = scale * Y.x() + 320.0f + gauss(rng);
      lm.y_px[li] = scale * Y.y() + 240.0f + gauss(rng);
      lm.confidence[li] = 1.0f;
    }
  }
  return frames;
}

void BM_SolveFrame_DefaultRig_Smoothed(benchmark::State& state) {
  auto rig = std::make_unique<DefaultRigModel>();
  if (!rig->Load()) {
    state.SkipWithError("default rig not available");
    return;
  }
  const SolverModel& model = rig->binding.model();
  ContractionSolver solver;
  if (!solver.Init(model, SolverConfig()).ok()) {
    state.SkipWithError("init failed");
    return;
  }
  TimeSequence(state, &solver, MakeDefaultRigSequence(model, *rig->rig).get());
  state.counters["muscles"] = model.num_muscles;
  state.counters["points"] = model.num_points;
}
BENCHMARK(BM_SolveFrame_DefaultRig_Smoothed);
#endif

void BM_SolveFrame_Lsq_Smoothed(benchmark::State& s) {
  SolveFrames(s, SolverMethod::kBoundedLeastSquares, true);
}
void BM_SolveFrame_Lsq_Raw(benchmark::State& s) {
  SolveFrames(s, SolverMethod::kBoundedLeastSquares, false);
}
void BM_SolveFrame_Eq4(benchmark::State& s) { SolveFrames(s, SolverMethod::kPaperEq4, true); }
BENCHMARK(BM_SolveFrame_Lsq_Smoothed);
BENCHMARK(BM_SolveFrame_Lsq_Raw);
BENCHMARK(BM_SolveFrame_Eq4);

// The linearised contraction problem of one frontal frame: A (136 x 31) and b, in model
// units, built from the synthetic Jacobian at c = 0.
struct LinearProblem {
  std::vector<float> A;  // row-major 136 x kM
  std::vector<float> b;
  std::vector<float> lo, hi;
  int rows = 0;
};

LinearProblem MakeProblem(const SyntheticFace& face) {
  LinearProblem p;
  float c[kM] = {}, xyz[SyntheticFace::kPoints * 3], jac[SyntheticFace::kPoints * 3 * kM];
  face.Evaluate(c, xyz, jac);
  float truth[kM] = {};
  truth[0] = 1.4f;  // beyond its bound: clamping and the bounded solve differ
  truth[3] = 0.3f;
  truth[11] = 0.5f;
  p.rows = 2 * SyntheticFace::kPoints;
  p.A.resize(p.rows * kM);
  p.b.assign(p.rows, 0.0f);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  for (int k = 0; k < SyntheticFace::kPoints; ++k) {
    for (int a = 0; a < 2; ++a) {
      const int r = 2 * k + a;
      const float sign = a == 0 ? 1.0f : -1.0f;  // frontal camera: image y = -model y
      for (int m = 0; m < kM; ++m) {
        p.A[r * kM + m] = sign * jac[(3 * k + a) * kM + m];
        p.b[r] += p.A[r * kM + m] * truth[m];
      }
      p.b[r] += noise(rng);
    }
  }
  p.lo.assign(face.model().lo, face.model().lo + kM);
  p.hi.assign(face.model().hi, face.model().hi + kM);
  return p;
}

void BM_ContractionStep_FixedSizeBoxQp(benchmark::State& state) {
  SyntheticFace face;
  const LinearProblem p = MakeProblem(face);
  using solver_detail::MatA;
  using solver_detail::MatM;
  using solver_detail::VecM;
  using solver_detail::VecR;
  auto ws = std::make_unique<std::tuple<MatA, VecR, MatM, VecM, VecM, solver_detail::BoxQp>>();
  auto& [A, b, H, g, x, qp] = *ws;
  test::AllocCounter counter;
  for (auto _ : state) {
    A.resize(p.rows, kM);
    b.resize(p.rows);
    for (int r = 0; r < p.rows; ++r) {
      for (int m = 0; m < kM; ++m) A(r, m) = p.A[r * kM + m];
      b[r] = p.b[r];
    }
    H.resize(kM, kM);
    H.noalias() = A.transpose() * A;
    H.diagonal().array() += 1e-3f;
    g.resize(kM);
    g.noalias() = A.transpose() * b;
    x.setZero(kM);
    qp.Solve(H, g, p.lo.data(), p.hi.data(), &x, 200);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["allocs_per_frame"] =
      benchmark::Counter(static_cast<double>(counter.count()) / state.iterations());
}
BENCHMARK(BM_ContractionStep_FixedSizeBoxQp);

void BM_ContractionStep_GenericQrClamp(benchmark::State& state) {
  SyntheticFace face;
  const LinearProblem p = MakeProblem(face);
  test::AllocCounter counter;
  for (auto _ : state) {
    // What a straightforward implementation does per frame: dynamic matrices, a rank-
    // revealing QR of the stacked [A; sqrt(lambda) I] system, then clamp into the box.
    Eigen::MatrixXf A(p.rows + kM, kM);
    Eigen::VectorXf b(p.rows + kM);
    for (int r = 0; r < p.rows; ++r) {
      for (int m = 0; m < kM; ++m) A(r, m) = p.A[r * kM + m];
      b[r] = p.b[r];
    }
    A.bottomRows(kM) = std::sqrt(1e-3f) * Eigen::MatrixXf::Identity(kM, kM);
    b.tail(kM).setZero();
    Eigen::ColPivHouseholderQR<Eigen::MatrixXf> qr(A);
    Eigen::VectorXf x = qr.solve(b);
    for (int m = 0; m < kM; ++m) x[m] = std::min(std::max(x[m], p.lo[m]), p.hi[m]);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["allocs_per_frame"] =
      benchmark::Counter(static_cast<double>(counter.count()) / state.iterations());
}
BENCHMARK(BM_ContractionStep_GenericQrClamp);

}  // namespace
}  // namespace myoface

BENCHMARK_MAIN();
