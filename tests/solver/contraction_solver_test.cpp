// ContractionSolver behaviour on the synthetic face: recovery, bounds, pose conventions,
// calibration, expressions/AUs, smoothing, the eq. (4) baseline, Init validation.
#include "myoface/solver/contraction_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "solver_test_frames.h"
#include "synthetic_face.h"

namespace myoface {
namespace {

using test::RenderFace;
using test::SyntheticFace;
using test::TruePose;
constexpr int kM = SyntheticFace::kMuscles;

// Seed from MYOFACE_TEST_SEED if set (printed, so a failure can be replayed).
uint32_t Seed() {
  const char* env = std::getenv("MYOFACE_TEST_SEED");
  const uint32_t seed = env ? static_cast<uint32_t>(std::strtoul(env, nullptr, 10)) : 20261213u;
  std::printf("seed %u\n", seed);
  return seed;
}

SolverConfig NoSmoothing() {
  SolverConfig c;
  c.smoothing.enabled = false;
  return c;
}

class SolverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    lm_ = std::make_unique<Landmarks>();
    st_ = std::make_unique<FaceState>();
  }
  void InitSolver(const SolverConfig& config) {
    const Status s = solver_.Init(face_.model(), config);
    ASSERT_TRUE(s.ok()) << s.message();
  }
  SyntheticFace face_;
  ContractionSolver solver_;
  std::unique_ptr<Landmarks> lm_;
  std::unique_ptr<FaceState> st_;
  float c_[kM] = {};
};

// A QP stopped by its iteration cap is reported, not used silently: the same frame that
// converges with the default cap reports every capped solve with a cap of one.
TEST_F(SolverTest, QpStoppedByItsIterationCapIsReportedNotConverged) {
  c_[0] = 0.7f;
  c_[5] = 0.3f;
  c_[4] = -0.6f;  // two-sided muscle on its negative side: bounds switch on and off
  c_[SyntheticFace::kJaw] = 0.5f;
  TruePose pose;
  pose.yaw_deg = 25.0f;
  RenderFace(face_, c_, pose, nullptr, 0.0f, nullptr, lm_.get());

  InitSolver(NoSmoothing());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ASSERT_TRUE(st_->valid);
  EXPECT_TRUE(solver_.last_stats().converged);
  EXPECT_EQ(solver_.last_stats().qp_unconverged, 0);

  SolverConfig capped = NoSmoothing();
  capped.qp_max_iterations = 1;
  ContractionSolver tiny;
  ASSERT_TRUE(tiny.Init(face_.model(), capped).ok());
  ASSERT_TRUE(tiny.Solve(*lm_, st_.get()).ok());
  const SolverStats stats = tiny.last_stats();
  EXPECT_FALSE(stats.converged);
  EXPECT_GT(stats.qp_unconverged, 0);
  // Each capped solve did its one factorisation, so there cannot be more of them than
  // QP iterations.
  EXPECT_LE(stats.qp_unconverged, stats.qp_iterations);
}

TEST_F(SolverTest, RecoversSparseContractionsAndTurnedPoseExactly) {
  InitSolver(NoSmoothing());
  c_[0] = 0.7f;
  c_[5] = 0.3f;
  c_[4] = -0.6f;                   // two-sided muscle, negative side
  c_[SyntheticFace::kJaw] = 0.5f;  // rotation kind
  TruePose pose;
  pose.yaw_deg = 25.0f;
  pose.pitch_deg = -12.0f;
  pose.roll_deg = 8.0f;
  RenderFace(face_, c_, pose, nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ASSERT_TRUE(st_->valid);
  EXPECT_FALSE(st_->calibrated);
  for (int m = 0; m < kM; ++m) EXPECT_NEAR(st_->contraction[m], c_[m], 2e-3) << "muscle " << m;
  EXPECT_NEAR(st_->pose.yaw_deg, 25.0f, 0.02f);
  EXPECT_NEAR(st_->pose.pitch_deg, -12.0f, 0.02f);
  EXPECT_NEAR(st_->pose.roll_deg, 8.0f, 0.02f);
  EXPECT_NEAR(st_->pose.scale, pose.scale, 1e-3f);
  EXPECT_NEAR(st_->pose.tx_px, pose.tx, 0.05f);
  EXPECT_NEAR(st_->pose.ty_px, pose.ty, 0.05f);
  EXPECT_LT(st_->residual_px, 0.01f);
  EXPECT_LT(test::AngleBetweenDeg(test::RotationOf(pose), st_->pose.quat_wxyz), 0.02f);
}

// The sparsity prior (docs/solver.md): under 1 px noise, muscles at rest stay closer to
// rest than without it, a two-sided muscle still reaches its negative side, and active
// muscles are still found. Same frames for both configurations.
TEST_F(SolverTest, SparsityPriorKeepsRestingMusclesAtRestAndTwoSidedMusclesNegative) {
  SolverConfig with_prior = NoSmoothing();
  SolverConfig without = NoSmoothing();
  without.sparsity = 0.0f;
  ASSERT_GT(with_prior.sparsity, 0.0f);  // on by default
  ContractionSolver plain;
  ASSERT_TRUE(plain.Init(face_.model(), without).ok());
  InitSolver(with_prior);
  c_[0] = 0.7f;
  c_[4] = -0.6f;  // two-sided, negative side
  c_[11] = 0.5f;
  c_[SyntheticFace::kJaw] = 0.4f;
  std::mt19937 rng(Seed());
  double rest_err_prior = 0, rest_err_plain = 0;
  int rest_exact = 0, rest_count = 0;
  constexpr int kFrames = 40;
  for (int f = 0; f < kFrames; ++f) {
    TruePose pose;
    pose.yaw_deg = -20.0f + f;
    RenderFace(face_, c_, pose, nullptr, 1.0f, &rng, lm_.get());
    solver_.Reset();
    plain.Reset();
    ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
    ASSERT_TRUE(st_->valid);
    FaceState ref;
    ASSERT_TRUE(plain.Solve(*lm_, &ref).ok());
    ASSERT_TRUE(ref.valid);
    EXPECT_LT(st_->contraction[4], -0.3f) << "frame " << f;
    EXPECT_GT(st_->contraction[0], 0.4f) << "frame " << f;
    EXPECT_GT(st_->contraction[11], 0.2f) << "frame " << f;
    for (int m = 0; m < kM; ++m) {
      if (c_[m] != 0.0f) continue;
      rest_err_prior += std::fabs(st_->contraction[m]);
      rest_err_plain += std::fabs(ref.contraction[m]);
      rest_exact += st_->contraction[m] == 0.0f;
      ++rest_count;
    }
  }
  std::printf(
      "resting muscles: mean |c| %.4f with the prior, %.4f without; %d of %d exactly at rest\n",
      rest_err_prior / rest_count, rest_err_plain / rest_count, rest_exact, rest_count);
  EXPECT_LT(rest_err_prior, 0.5 * rest_err_plain);
  EXPECT_GT(rest_exact, rest_count / 2);
}

TEST_F(SolverTest, FrontalPoseIsZeroAnglesAndQuaternionOfDiag1m1m1) {
  InitSolver(NoSmoothing());
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ASSERT_TRUE(st_->valid);
  EXPECT_NEAR(st_->pose.yaw_deg, 0.0f, 1e-2f);
  EXPECT_NEAR(st_->pose.pitch_deg, 0.0f, 1e-2f);
  EXPECT_NEAR(st_->pose.roll_deg, 0.0f, 1e-2f);
  // diag(1,-1,-1) is a half turn about x: q = (0, 1, 0, 0) up to sign.
  EXPECT_NEAR(std::fabs(st_->pose.quat_wxyz[1]), 1.0f, 1e-4f);
  for (int m = 0; m < kM; ++m) EXPECT_NEAR(st_->contraction[m], 0.0f, 1e-3f);
}

TEST_F(SolverTest, YawSignFollowsModelYAxis) {
  // Positive yaw turns the face's +z (nose) towards model +x, i.e. image right: the nose
  // tip moves right of the eye-corner midpoint.
  InitSolver(NoSmoothing());
  TruePose pose;
  pose.yaw_deg = 20.0f;
  RenderFace(face_, c_, pose, nullptr, 0.0f, nullptr, lm_.get());
  EXPECT_GT(lm_->x_px[30], 0.5f * (lm_->x_px[39] + lm_->x_px[42]));
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_NEAR(st_->pose.yaw_deg, 20.0f, 0.02f);
}

TEST_F(SolverTest, BoundsHoldExactlyUnderNoiseAndBeyondRangeMotion) {
  InitSolver(NoSmoothing());
  std::mt19937 rng(Seed());
  // Muscle 0 pushed past its upper bound (1.6 of range) and the rest at rest: the bounded
  // solve must return exactly hi for muscle 0 and stay within [lo, hi] everywhere.
  c_[0] = 1.6f;
  RenderFace(face_, c_, TruePose(), nullptr, 1.0f, &rng, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ASSERT_TRUE(st_->valid);
  EXPECT_EQ(st_->contraction[0], face_.model().hi[0]);
  for (int m = 0; m < kM; ++m) {
    EXPECT_GE(st_->contraction[m], face_.model().lo[m]);
    EXPECT_LE(st_->contraction[m], face_.model().hi[m]);
  }
}

// RMS distance between the landmarks and the face at c seen with a solved pose.
float ReprojectionRms(const SyntheticFace& face, const float* c, const HeadPose& pose,
                      const Landmarks& lm) {
  float xyz[SyntheticFace::kPoints * 3];
  face.Evaluate(c, xyz, nullptr);
  const Eigen::Matrix3f R =
      Eigen::Quaternionf(pose.quat_wxyz[0], pose.quat_wxyz[1], pose.quat_wxyz[2], pose.quat_wxyz[3])
          .normalized()
          .toRotationMatrix();
  double sum = 0;
  for (int k = 0; k < SyntheticFace::kPoints; ++k) {
    const Eigen::Vector3f Y = R * Eigen::Vector3f(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    const double du = pose.scale * Y.x() + pose.tx_px - lm.x_px[k];
    const double dv = pose.scale * Y.y() + pose.ty_px - lm.y_px[k];
    sum += du * du + dv * dv;
  }
  return static_cast<float>(std::sqrt(sum / SyntheticFace::kPoints));
}

TEST_F(SolverTest, BoundedSolveFitsBetterThanClampingTheUnboundedSolution) {
  // Motion beyond muscle 0's range: the exact bounded solve re-fits the other muscles
  // (and the pose) given c0 = hi; clamping an unbounded solve does not, so its
  // reprojection is worse. (lambda = 0 so that both minimise the same data term; no
  // identity modes, which would take up part of the motion beyond the range and which
  // ReprojectionRms does not model.)
  SolverConfig config = NoSmoothing();
  config.lambda = 0.0f;
  config.identity = false;
  InitSolver(config);
  std::vector<float> lo(kM, -1e6f), hi(kM, 1e6f);
  SolverModel loose = face_.model();
  loose.lo = lo.data();
  loose.hi = hi.data();
  ContractionSolver unbounded;
  ASSERT_TRUE(unbounded.Init(loose, config).ok());
  c_[0] = 1.5f;
  c_[1] = 0.4f;
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  auto st2 = std::make_unique<FaceState>();
  ASSERT_TRUE(unbounded.Solve(*lm_, st2.get()).ok());
  EXPECT_NEAR(st2->contraction[0], 1.5f, 5e-3f);  // unbounded: exact
  float clamped[kM];
  for (int m = 0; m < kM; ++m) {
    clamped[m] =
        std::fmin(std::fmax(st2->contraction[m], face_.model().lo[m]), face_.model().hi[m]);
  }
  EXPECT_EQ(st_->contraction[0], 1.0f);
  const float bounded_rms = ReprojectionRms(face_, st_->contraction, st_->pose, *lm_);
  const float clamped_rms = ReprojectionRms(face_, clamped, st2->pose, *lm_);
  std::printf("reprojection: bounded %.3f px, clamped %.3f px\n", bounded_rms, clamped_rms);
  EXPECT_NEAR(bounded_rms, st_->residual_px, 1e-3f);
  EXPECT_LT(bounded_rms, 0.9f * clamped_rms);
}

TEST_F(SolverTest, TemporalPriorAndWarmStartKeepASteadyFaceSteady) {
  // mu = 100 model units^2 per range^2 is comparable to a muscle's own column norm
  // (~10 mm over a few points), so it should damp frame-to-frame noise clearly.
  // The sparsity prior is off here so the temporal prior's own effect is measured (the
  // sparsity prior alone already reduces this jitter, see SparsityPrior... above).
  SolverConfig config = NoSmoothing();
  config.mu = 100.0f;
  config.sparsity = 0.0f;
  InitSolver(config);
  std::mt19937 rng(Seed());
  c_[2] = 0.5f;
  double jitter_with = 0, jitter_without = 0;
  float prev = 0;
  for (int f = 0; f < 100; ++f) {
    RenderFace(face_, c_, TruePose(), nullptr, 1.0f, &rng, lm_.get());
    lm_->time_s = f / 30.0;
    ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
    if (f > 0) jitter_with += std::fabs(st_->contraction[2] - prev);
    prev = st_->contraction[2];
  }
  ContractionSolver plain;
  ASSERT_TRUE(plain.Init(face_.model(), NoSmoothing()).ok());
  rng.seed(Seed());
  config.mu = 0.0f;
  ASSERT_TRUE(plain.Init(face_.model(), config).ok());
  for (int f = 0; f < 100; ++f) {
    RenderFace(face_, c_, TruePose(), nullptr, 1.0f, &rng, lm_.get());
    lm_->time_s = f / 30.0;
    ASSERT_TRUE(plain.Solve(*lm_, st_.get()).ok());
    if (f > 0) jitter_without += std::fabs(st_->contraction[2] - prev);
    prev = st_->contraction[2];
  }
  EXPECT_LT(jitter_with, 0.5 * jitter_without);
}

TEST_F(SolverTest, WarmStepAcceptanceGivesTheConvergedAnswerOnAMovingFace) {
  // A warm-started frame takes the first small Gauss-Newton step as its answer
  // (warm_step_tol). Checked against the same solver iterated to a tight tolerance
  // (warm_step_tol = 0, up to 10 iterations) on a moving face: a smile and the jaw (the
  // rotation kind) building up and relaxing, a two-sided muscle swinging through rest,
  // the head turning +-20 deg and nodding, 0.5 px noise. Both see the same frames.
  // The automatic neutral and the identity modes are off: each solver would settle its
  // own neutral from its own answers, and hold identity coefficients from the first (cold)
  // frame, whose iteration count differs between the two; they would no longer solve the
  // same problem on the warm frames this compares.
  SolverConfig fast = NoSmoothing();
  fast.auto_neutral = false;
  fast.identity = false;
  SolverConfig exact = fast;
  exact.warm_step_tol = 0.0f;
  exact.alternations = 10;
  exact.convergence_tol = 1e-5f;
  ContractionSolver a, b;
  ASSERT_TRUE(a.Init(face_.model(), fast).ok());
  ASSERT_TRUE(b.Init(face_.model(), exact).ok());
  auto sb = std::make_unique<FaceState>();
  std::mt19937 rng(Seed());
  const float* lo = face_.model().lo;
  const float* hi = face_.model().hi;
  int two_sided = -1;
  for (int m = 0; m < kM && two_sided < 0; ++m) two_sided = lo[m] < 0.0f && hi[m] > 0.0f ? m : -1;
  ASSERT_GE(two_sided, 0) << "the synthetic face has no two-sided muscle";
  double worst_c = 0, worst_deg = 0, iters_a = 0, iters_b = 0;
  int cold_resolves = 0;
  constexpr int kFrames = 300;
  for (int f = 0; f < kFrames; ++f) {
    const float t = f / 30.0f;
    const float wave = 0.5f - 0.5f * std::cos(t * 1.7f);
    float c[kM] = {};
    c[0] = 0.7f * wave * hi[0];
    c[3] = 0.4f * wave * hi[3];
    c[SyntheticFace::kJaw] = 0.5f * wave * hi[SyntheticFace::kJaw];
    c[two_sided] =
        0.6f * std::sin(t * 2.3f) * (std::sin(t * 2.3f) > 0 ? hi[two_sided] : -lo[two_sided]);
    TruePose pose;
    pose.yaw_deg = 20.0f * std::sin(t * 0.9f);
    pose.pitch_deg = 8.0f * std::sin(t * 1.3f);
    RenderFace(face_, c, pose, nullptr, 0.5f, &rng, lm_.get());
    lm_->time_s = t;
    ASSERT_TRUE(a.Solve(*lm_, st_.get()).ok());
    ASSERT_TRUE(b.Solve(*lm_, sb.get()).ok());
    ASSERT_TRUE(st_->valid && sb->valid) << "frame " << f;
    // Frame 0 is solved cold (no previous frame): there the shortcut does not apply and
    // the two differ only by their iteration caps (3 vs 10 reweighting iterations).
    if (f == 0) continue;
    iters_a += a.last_stats().iterations;
    iters_b += b.last_stats().iterations;
    cold_resolves += a.last_stats().cold_resolve ? 1 : 0;
    EXPECT_TRUE(a.last_stats().converged) << "frame " << f;
    for (int m = 0; m < kM; ++m) {
      worst_c = std::max(worst_c,
                         std::fabs(static_cast<double>(st_->contraction[m] - sb->contraction[m])) /
                             (hi[m] - lo[m]));
    }
    const Eigen::Quaternionf qa(st_->pose.quat_wxyz[0], st_->pose.quat_wxyz[1],
                                st_->pose.quat_wxyz[2], st_->pose.quat_wxyz[3]);
    worst_deg =
        std::max(worst_deg, test::AngleBetweenDeg(qa.toRotationMatrix(), sb->pose.quat_wxyz) + 0.0);
  }
  std::printf(
      "largest difference: contraction %.5f of range, pose %.4f deg; iterations per frame %.2f vs "
      "%.2f\n",
      worst_c, worst_deg, iters_a / (kFrames - 1), iters_b / (kFrames - 1));
  EXPECT_LT(worst_c, 0.003);  // 0.3 % of the range, at 0.5 px noise
  EXPECT_LT(worst_deg, 0.02);
  // And the shortcut is really taken: close to one iteration per frame, where iterating
  // to convergence needs two or more.
  EXPECT_LT(iters_a / (kFrames - 1), 1.3);
  EXPECT_GT(iters_b / (kFrames - 1), 1.8);
  // Smooth motion is no jump: the warm start is kept on every frame (SolverConfig::jump_tol).
  EXPECT_EQ(cold_resolves, 0);
}

TEST_F(SolverTest, OneEuroSmoothingReducesJitterAndCanBeOff) {
  std::mt19937 rng(Seed());
  auto run = [&](bool smoothing) {
    SolverConfig config = NoSmoothing();
    config.mu = 0.0f;
    config.smoothing.enabled = smoothing;
    ContractionSolver s;
    EXPECT_TRUE(s.Init(face_.model(), config).ok());
    rng.seed(99);
    double jitter = 0;
    float prev = 0, prev_yaw = 0;
    double yaw_jitter = 0;
    for (int f = 0; f < 60; ++f) {
      c_[2] = 0.5f;
      RenderFace(face_, c_, TruePose(), nullptr, 1.0f, &rng, lm_.get());
      lm_->time_s = f / 30.0;
      EXPECT_TRUE(s.Solve(*lm_, st_.get()).ok());
      if (f > 0) {
        jitter += std::fabs(st_->contraction[2] - prev);
        yaw_jitter += std::fabs(st_->pose.yaw_deg - prev_yaw);
      }
      prev = st_->contraction[2];
      prev_yaw = st_->pose.yaw_deg;
    }
    return std::make_pair(jitter, yaw_jitter);
  };
  const auto off = run(false), on = run(true);
  EXPECT_LT(on.first, 0.5 * off.first);
  EXPECT_LT(on.second, 0.5 * off.second);
}

TEST_F(SolverTest, CalibratedNeutralRemovesIdentityShape) {
  // A person whose face differs from the model (wider mouth, higher brows): without
  // calibration and without the identity modes their expression is misread; the identity
  // modes take up most of the shape, and the calibration nearly all of it.
  SolverConfig no_identity = NoSmoothing();
  no_identity.identity = false;
  InitSolver(no_identity);
  std::mt19937 rng(Seed());
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::vector<float> identity(3 * SyntheticFace::kPoints, 0.0f);
  for (int k = 48; k < 68; ++k)
    identity[3 * k] = (face_.model().neutral_xyz[3 * k] > 0 ? 3.0f : -3.0f);
  for (int k = 17; k < 27; ++k) identity[3 * k + 1] = 3.0f;
  for (int k = 0; k < SyntheticFace::kPoints; ++k) {
    identity[3 * k] += 0.5f * gauss(rng);
    identity[3 * k + 1] += 0.5f * gauss(rng);
  }
  std::vector<Landmarks> neutral(9);
  for (int f = 0; f < 9; ++f) {
    TruePose p;
    p.yaw_deg = -8.0f + 2.0f * f;  // moderate head motion while calibrating
    p.pitch_deg = 3.0f;
    RenderFace(face_, c_, p, identity.data(), 0.3f, &rng, &neutral[f]);
  }
  // An expression of that person.
  float expr[kM] = {};
  expr[6] = 0.6f;
  TruePose pose;
  pose.yaw_deg = 15.0f;
  RenderFace(face_, expr, pose, identity.data(), 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  double err_uncal = 0;
  for (int m = 0; m < kM; ++m) err_uncal += std::fabs(st_->contraction[m] - expr[m]);
  {
    ContractionSolver with_identity;
    ASSERT_TRUE(with_identity.Init(face_.model(), NoSmoothing()).ok());
    auto st = std::make_unique<FaceState>();
    ASSERT_TRUE(with_identity.Solve(*lm_, st.get()).ok());
    double err_identity = 0;
    for (int m = 0; m < kM; ++m) err_identity += std::fabs(st->contraction[m] - expr[m]);
    std::printf("sum |c error|: without identity modes %.3f, with %.3f\n", err_uncal, err_identity);
    EXPECT_LT(err_identity, 0.25 * err_uncal);
  }

  auto cal = std::make_unique<PersonCalibration>();
  const Status s = solver_.CalibrateNeutral(neutral.data(), 9, cal.get());
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(cal->neutral_frames, 9);
  ASSERT_TRUE(solver_.SetCalibration(*cal).ok());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_TRUE(st_->calibrated);
  double err_cal = 0;
  for (int m = 0; m < kM; ++m) err_cal += std::fabs(st_->contraction[m] - expr[m]);
  std::printf("sum |c error|: uncalibrated %.3f, calibrated %.3f\n", err_uncal, err_cal);
  EXPECT_GT(err_uncal, 1.0);
  EXPECT_LT(err_cal, 0.25 * err_uncal);
  EXPECT_NEAR(st_->contraction[6], 0.6f, 0.05f);
}

TEST_F(SolverTest, GainCalibrationMapsAWeakSmileOntoTheRigExpression) {
  // This person only reaches 50 % of the rig's happiness muscles: gains of ~2 fix it.
  InitSolver(NoSmoothing());
  const float* happy = face_.expression(SyntheticFace::kHappiness);
  float weak[kM];
  for (int m = 0; m < kM; ++m) weak[m] = 0.5f * happy[m];
  std::vector<Landmarks> posed(3);
  const int labels[3] = {SyntheticFace::kHappiness, SyntheticFace::kHappiness,
                         SyntheticFace::kHappiness};
  for (int f = 0; f < 3; ++f) {
    TruePose p;
    p.yaw_deg = 10.0f * (f - 1);
    RenderFace(face_, weak, p, nullptr, 0.0f, nullptr, &posed[f]);
  }
  auto cal = std::make_unique<PersonCalibration>();
  cal->num_points = SyntheticFace::kPoints;
  cal->num_muscles = kM;
  const Status s = solver_.CalibrateGains(posed.data(), labels, 3, cal.get());
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_TRUE(cal->has_gains);
  for (int m = 0; m < kM; ++m) {
    if (happy[m] > 0) {
      EXPECT_NEAR(cal->gain[m], 2.0f, 0.05f) << "muscle " << m;
    } else {
      EXPECT_EQ(cal->gain[m], 1.0f) << "muscle " << m;
    }
  }
  ASSERT_TRUE(solver_.SetCalibration(*cal).ok());
  RenderFace(face_, weak, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  for (int m = 0; m < kM; ++m) EXPECT_NEAR(st_->contraction[m], happy[m], 0.02f) << "muscle " << m;
  EXPECT_EQ(st_->top_expression, SyntheticFace::kHappiness);
  EXPECT_GT(st_->top_confidence, 0.95f);
}

TEST_F(SolverTest, ExpressionWeightsAreANonNegativeMixSummingToAtMostOne) {
  InitSolver(NoSmoothing());
  const float* happy = face_.expression(SyntheticFace::kHappiness);
  const float* surprise = face_.expression(SyntheticFace::kSurprise);
  // 60 % happiness.
  for (int m = 0; m < kM; ++m) c_[m] = 0.6f * happy[m];
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_EQ(st_->num_expressions, face_.model().num_expressions);
  EXPECT_EQ(st_->top_expression, SyntheticFace::kHappiness);
  EXPECT_NEAR(st_->expression_weight[SyntheticFace::kHappiness], 0.6f, 0.01f);
  EXPECT_NEAR(st_->top_confidence, 0.6f, 0.01f);
  // Full happiness + full surprise: the unconstrained mix would sum to 2; the fit keeps
  // the sum at 1 and splits it evenly (the two vectors are orthogonal and equally long).
  for (int m = 0; m < kM; ++m) c_[m] = happy[m] + surprise[m];
  solver_.Reset();
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  float sum = 0;
  for (int e = 0; e < st_->num_expressions; ++e) {
    EXPECT_GE(st_->expression_weight[e], 0.0f);
    sum += st_->expression_weight[e];
  }
  EXPECT_NEAR(sum, 1.0f, 1e-3f);
  EXPECT_NEAR(st_->expression_weight[SyntheticFace::kHappiness], 0.5f, 0.02f);
  EXPECT_NEAR(st_->expression_weight[SyntheticFace::kSurprise], 0.5f, 0.02f);
  EXPECT_EQ(st_->expression_weight[SyntheticFace::kNeutral], 0.0f);
  // Rest (a new sequence, so the temporal prior does not pull): neutral wins, confidence 1.
  solver_.Reset();
  for (int m = 0; m < kM; ++m) c_[m] = 0;
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_EQ(st_->top_expression, -1);
  EXPECT_NEAR(st_->top_confidence, 1.0f, 1e-3f);
}

TEST_F(SolverTest, ActionUnitsEyeClosureAndJawOpenFollowTheirMuscles) {
  InitSolver(NoSmoothing());
  const SolverModel& model = face_.model();
  c_[model.eye_close_muscle_left] = 0.8f;
  c_[model.jaw_open_muscle] = 0.4f;
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_NEAR(st_->eye_closure_left, 0.8f, 5e-3f);
  EXPECT_NEAR(st_->eye_closure_right, 0.0f, 5e-3f);
  EXPECT_NEAR(st_->jaw_open, 0.4f, 5e-3f);
  ASSERT_EQ(st_->num_action_units, model.num_action_units);
  // Expected from the table: AU a = sum_m share(a, m) * normalised c_m.
  for (int a = 0; a < model.num_action_units; ++a) {
    float expected = 0;
    for (int m = 0; m < kM; ++m) {
      const float rest = std::fmax(model.lo[m], 0.0f);
      expected += model.au_from_muscle[a * kM + m] * (c_[m] - rest) / (model.hi[m] - rest);
    }
    EXPECT_EQ(st_->au_number[a], model.au_number[a]);
    EXPECT_NEAR(st_->au_intensity[a], std::fmin(expected, 1.0f), 5e-3f)
        << "AU " << model.au_number[a];
  }
}

TEST_F(SolverTest, PaperEq4RecoversASingleLinearMuscleFrontal) {
  SolverConfig config = NoSmoothing();
  config.method = SolverMethod::kPaperEq4;
  InitSolver(config);
  c_[7] = 0.45f;
  RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ASSERT_TRUE(st_->valid);
  // c_i = (x'_j - x_j) . d / |d|^2 on that muscle's own point: exact when only it moves.
  EXPECT_NEAR(st_->contraction[7], 0.45f, 1e-3f);
  EXPECT_NEAR(st_->pose.roll_deg, 0.0f, 1e-2f);
}

TEST_F(SolverTest, InitRejectsBadModelsAndConfigsWithNamedFields) {
  SolverModel model = face_.model();
  model.num_muscles = kMaxMuscles + 1;
  Status s = solver_.Init(model, SolverConfig());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("num_muscles"), std::string::npos) << s.message();
  std::vector<float> bad_hi(face_.model().hi, face_.model().hi + kM);
  bad_hi[3] = -1.0f;
  model = face_.model();
  model.hi = bad_hi.data();
  s = solver_.Init(model, SolverConfig());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("muscle 3"), std::string::npos) << s.message();
  SolverConfig config;
  config.smoothing.min_cutoff_hz = 0.0f;
  s = solver_.Init(face_.model(), config);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("min_cutoff_hz"), std::string::npos) << s.message();
  for (float bad : {0.0f, 1.5f, NAN}) {
    config = SolverConfig();
    config.expression_prior = bad;
    s = solver_.Init(face_.model(), config);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(std::string(s.message()).find("expression_prior"), std::string::npos) << s.message();
  }
  for (float bad : {-1.0f, NAN}) {
    config = SolverConfig();
    config.auto_neutral_test = bad;
    s = solver_.Init(face_.model(), config);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(std::string(s.message()).find("auto_neutral_test"), std::string::npos) << s.message();
  }
  for (float bad : {-0.1f, 1.5f, NAN}) {
    config = SolverConfig();
    config.auto_neutral_support = bad;
    s = solver_.Init(face_.model(), config);
    EXPECT_FALSE(s.ok()) << bad;
    EXPECT_NE(std::string(s.message()).find("auto_neutral_support"), std::string::npos)
        << s.message();
  }
  config = SolverConfig();
  config.landmark_count = 20;  // the model maps iBUG points up to 67
  s = solver_.Init(face_.model(), config);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("landmark_index"), std::string::npos) << s.message();
  EXPECT_FALSE(solver_.initialized());
  EXPECT_FALSE(solver_.Solve(*lm_, st_.get()).ok());
}

TEST_F(SolverTest, CalibrationMustMatchTheRig) {
  InitSolver(NoSmoothing());
  PersonCalibration cal;
  cal.num_points = 10;
  cal.num_muscles = kM;
  EXPECT_FALSE(solver_.SetCalibration(cal).ok());
}

}  // namespace
}  // namespace myoface
