// Accuracy on the project's default rig through the core's RigSolverBinding (the solver
// model the runtime really uses): issue 4's sigma = 0 recovery targets, and a loose
// version of the sigma = 1 px bound, with fixed seeds. The full table comes from
// `myoface eval-solver` (docs/solver.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "myoface/solver/contraction_solver.h"
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/solver_accuracy.h"

namespace myoface {
namespace {

class DefaultRigAccuracy : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::strstr(DefaultRigSourceName(), "models/default") == nullptr) {
      GTEST_SKIP() << "built-in rig is " << DefaultRigSourceName() << ", not models/default";
    }
    size_t size = 0;
    const uint8_t* blob = DefaultRigBlob(&size);
    size_t rig_bytes = 0;
    ASSERT_TRUE(RigArenaBytes(blob, size, &rig_bytes).ok());
    // The binding's size depends on the loaded rig; give the loader its share first.
    rig_buffer_.assign(rig_bytes + 64, 0);
    rig_arena_ = std::make_unique<Arena>(rig_buffer_.data(), rig_buffer_.size());
    const Status st = LoadRig(blob, size, rig_arena_.get(), &rig_);
    ASSERT_TRUE(st.ok()) << st.message();
    binding_buffer_.assign(RigSolverBinding::ArenaBytes(*rig_), 0);
    binding_arena_ = std::make_unique<Arena>(binding_buffer_.data(), binding_buffer_.size());
    binding_ = std::make_unique<RigSolverBinding>();
    const Status sb = binding_->Init(*rig_, binding_arena_.get());
    ASSERT_TRUE(sb.ok()) << sb.message();
  }

  AccuracyResult Eval(SolverMethod method, float noise, bool frontal, int draws, bool video = false,
                      float jump_tol = SolverConfig().jump_tol, bool auto_neutral = true,
                      bool calibrated = false,
                      float noise_cap_px = SolverConfig().prior_noise_cap_px) {
    SolverConfig config;
    config.method = method;
    config.jump_tol = jump_tol;
    config.auto_neutral = auto_neutral;
    config.prior_noise_cap_px = noise_cap_px;
    AccuracyEvalConfig eval;
    eval.calibrated = calibrated;
    eval.draws = draws;
    eval.seed = 2026;
    eval.noise_px = noise;
    eval.frontal = frontal;
    eval.video = video;
    AccuracyResult r;
    const Status st = EvaluateSolverAccuracy(binding_->model(), config, eval, &r);
    EXPECT_TRUE(st.ok()) << st.message();
    std::printf(
        "%s sigma=%.1f %s: MAE %.4f (max %.3f) pose %.3f deg (max %.3f) reproj %.3f px invalid "
        "%d\n",
        SolverMethodName(method), noise, frontal ? "frontal" : "posed", r.contraction_mae,
        r.contraction_max, r.pose_error_deg, r.pose_error_max_deg, r.reprojection_px, r.invalid);
    return r;
  }

  std::vector<unsigned char> rig_buffer_, binding_buffer_;
  std::unique_ptr<Arena> rig_arena_, binding_arena_;
  const Rig* rig_ = nullptr;
  std::unique_ptr<RigSolverBinding> binding_;
};

TEST_F(DefaultRigAccuracy, NoiseFreeFrontal) {
  const AccuracyResult r = Eval(SolverMethod::kBoundedLeastSquares, 0.0f, true, 100);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.01);
  EXPECT_LT(r.pose_error_deg, 0.1);
}

TEST_F(DefaultRigAccuracy, NoiseFreePosed) {
  const AccuracyResult r = Eval(SolverMethod::kBoundedLeastSquares, 0.0f, false, 100);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.01);
  EXPECT_LT(r.pose_error_deg, 0.1);
}

TEST_F(DefaultRigAccuracy, OnePixelNoiseLooseBound) {
  // Measured (this seed, 100 draws): MAE 2.66 % of range, pose 0.25 deg (3.24 % on the
  // rig before AU6/7/14/16/17/20 were made more observable, 6.9 % without the sparsity
  // prior). Issue target 3 % / 1 deg, met by the eval-solver protocol (docs/solver.md).
  // The bound sits above the measurement by ~0.6 % of range (seed-to-seed spread is
  // ~0.2 %), loose enough for other architectures' rounding, tight enough to catch a rig
  // or solver change that loses the target's margin.
  const AccuracyResult r = Eval(SolverMethod::kBoundedLeastSquares, 1.0f, false, 100);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.033);
  EXPECT_LT(r.pose_error_deg, 1.0);
}

TEST_F(DefaultRigAccuracy, OnePixelNoiseWithACalibratedNeutral) {
  // Calibrated on the rig's own neutral (as a person's calibration), the priors' noise is
  // capped at prior_noise_cap_px (1 px): the 3 % / 1 deg hold (measured, 200
  // draws of eval-solver --calibrated: 2.78 %; these 100: 2.74 %). A lower cap would let
  // more of the real photos' weak muscles fire, but at 0.5 px the sparsity prior is too
  // weak for 1 px of noise (4.18 %; these 100: 4.08 %): docs/solver.md, "Real faces".
  const AccuracyResult noise_free = Eval(SolverMethod::kBoundedLeastSquares, 0.0f, false, 100,
                                         false, SolverConfig().jump_tol, true, true);
  EXPECT_EQ(noise_free.invalid, 0);
  EXPECT_LT(noise_free.contraction_mae, 0.01);
  const AccuracyResult r = Eval(SolverMethod::kBoundedLeastSquares, 1.0f, false, 100, false,
                                SolverConfig().jump_tol, true, true);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.033);
  EXPECT_LT(r.pose_error_deg, 1.0);
  const AccuracyResult low_cap = Eval(SolverMethod::kBoundedLeastSquares, 1.0f, false, 100, false,
                                      SolverConfig().jump_tol, true, true, 0.5f);
  EXPECT_GT(low_cap.contraction_mae, r.contraction_mae + 0.005);
}

TEST_F(DefaultRigAccuracy, LeastSquaresBeatsEq4) {
  for (float noise : {0.0f, 1.0f, 2.0f}) {
    const AccuracyResult lsq = Eval(SolverMethod::kBoundedLeastSquares, noise, false, 40);
    const AccuracyResult eq4 = Eval(SolverMethod::kPaperEq4, noise, false, 40);
    EXPECT_LT(lsq.contraction_mae, eq4.contraction_mae) << "noise " << noise;
  }
}

// A synthetic stranger on video: the default rig's face with its brows 3 mm higher and its
// mouth 4 mm narrower (what real people's neutral photos showed), frontal, 30 fps, 0.3 px
// noise: 5 s neutral, a smile held for 10 s, 2 s neutral again. The automatic neutral takes
// over within the first seconds; the held smile still reads as a smile at its end (it did
// not become the neutral), and the face reads neutral again afterwards.
class StrangerVideo : public DefaultRigAccuracy {
 protected:
  Landmarks Frame(const float* c, double t, unsigned* seed, float noise_px = 0.3f) {
    const SolverModel& m = binding_->model();
    std::vector<float> xyz(3 * m.num_points);
    m.evaluate(m.evaluate_ctx, c, xyz.data(), nullptr);
    Landmarks lm;
    lm.count = 68;
    lm.success = true;
    lm.time_s = t;
    lm.frame = static_cast<uint64_t>(t * 30.0 + 0.5);
    auto noise = [seed, noise_px] {
      *seed = *seed * 1664525u + 1013904223u;  // LCG: fixed frames for a fixed seed
      return noise_px * (static_cast<float>(*seed >> 8) / 16777216.0f - 0.5f) * 3.4641f;
    };
    for (int k = 0; k < m.num_points; ++k) {
      const int li = m.landmark_index[k];
      if (li < 0) continue;
      float x = xyz[3 * k], y = xyz[3 * k + 1];
      if (li >= 17 && li <= 26) y += 3.0f;                 // brows higher
      if (li >= 48 && li <= 67) x *= 1.0f - 4.0f / 50.0f;  // mouth 4 mm narrower
      lm.x_px[li] = 320.0f + 1.5f * x + noise();
      lm.y_px[li] = 240.0f - 1.5f * y + noise();
      lm.confidence[li] = 1.0f;
    }
    return lm;
  }
};

TEST_F(StrangerVideo, AutomaticNeutralSettlesAndAHeldSmileDoesNotBecomeIt) {
  const SolverModel& m = binding_->model();
  ContractionSolver solver;
  ASSERT_TRUE(solver.Init(m, SolverConfig()).ok());
  const int happiness = rig_->FindExpression("happiness");
  ASSERT_GE(happiness, 0);
  std::vector<float> rest(m.num_muscles, 0.0f), smile(m.num_muscles, 0.0f);
  const float* proto = rig_->expression_contractions(happiness);
  for (int i = 0; i < m.num_muscles; ++i) smile[i] = proto[i];
  unsigned seed = 7;
  FaceState st;
  int frame = 0;
  bool automatic_by_5s = false;
  int smile_end_happy = 0, after_neutral = 0, after_frames = 0;
  for (; frame < 17 * 30; ++frame) {
    const double t = frame / 30.0;
    const bool smiling = t >= 5.0 && t < 15.0;
    const Landmarks lm = Frame(smiling ? smile.data() : rest.data(), t, &seed);
    ASSERT_TRUE(solver.Solve(lm, &st).ok());
    ASSERT_TRUE(st.valid);
    if (frame == 5 * 30 - 1) automatic_by_5s = st.neutral_source == NeutralSource::kAutomatic;
    if (t >= 14.0 && t < 15.0) smile_end_happy += st.top_expression == happiness;
    if (t >= 16.0) {
      ++after_frames;
      after_neutral += st.top_expression == -1;
    }
  }
  EXPECT_TRUE(automatic_by_5s);
  EXPECT_EQ(st.neutral_source, NeutralSource::kAutomatic);
  EXPECT_GT(st.neutral_confidence, 0.5f);
  EXPECT_GE(smile_end_happy, 27) << "of 30 frames in the smile's last second";
  EXPECT_GE(after_neutral, after_frames - 3) << "of " << after_frames << " frames after the smile";
}

// SolverConfig::auto_neutral_test: a stranger whose every frame carries a different random
// expression (each muscle active with p = 0.25, as eval-solver draws them; 1 px noise, a
// new face every 1/30 s) still gets the automatic neutral within 5 s, because the shape
// offset is the same in every sample while the expressions differ, and it reads the
// expressions better than the rig's neutral with the identity modes does.
TEST_F(StrangerVideo, AStrangersShapeIsTakenUpFromFramesThatAllCarryExpression) {
  const SolverModel& m = binding_->model();
  SolverConfig with, without;
  with.smoothing.enabled = without.smoothing.enabled = false;
  without.auto_neutral = false;
  ContractionSolver s_with, s_without;
  ASSERT_TRUE(s_with.Init(m, with).ok());
  ASSERT_TRUE(s_without.Init(m, without).ok());
  std::mt19937 rng(15);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> c(m.num_muscles);
  unsigned seed = 3;
  FaceState a, b;
  bool automatic_by_5s = false;
  double err_with = 0.0, err_without = 0.0;
  int scored = 0;
  for (int frame = 0; frame < 8 * 30; ++frame) {
    for (int k = 0; k < m.num_muscles; ++k) {
      const float rest = std::max(m.lo[k], std::min(m.hi[k], 0.0f));
      const float far = (m.hi[k] - rest >= rest - m.lo[k]) ? m.hi[k] : m.lo[k];
      const bool active = unit(rng) < 0.25f;
      const float pick = unit(rng);
      c[k] = active ? rest + pick * (far - rest) : rest;
    }
    const Landmarks lm = Frame(c.data(), frame / 30.0, &seed, 1.0f);
    ASSERT_TRUE(s_with.Solve(lm, &a).ok());
    ASSERT_TRUE(s_without.Solve(lm, &b).ok());
    ASSERT_TRUE(a.valid && b.valid);
    if (frame == 5 * 30 - 1) automatic_by_5s = a.neutral_source == NeutralSource::kAutomatic;
    if (frame < 6 * 30) continue;
    for (int k = 0; k < m.num_muscles; ++k) {
      const double range = m.hi[k] - m.lo[k];
      err_with += std::fabs(a.contraction[k] - c[k]) / range;
      err_without += std::fabs(b.contraction[k] - c[k]) / range;
    }
    scored += m.num_muscles;
  }
  EXPECT_TRUE(automatic_by_5s);
  EXPECT_EQ(a.neutral_source, NeutralSource::kAutomatic);
  EXPECT_EQ(b.neutral_source, NeutralSource::kModel);
  std::printf("stranger, random expressions, last 2 s: MAE %.4f automatic, %.4f without\n",
              err_with / scored, err_without / scored);
  EXPECT_LT(err_with / scored, err_without / scored - 0.005);
}

// SolverConfig::identity_test: on the rig's own face (1 px noise) the identity modes only
// take up noise, so the cold solve drops them and answers exactly as a solver without them;
// on a stranger (brows 3 mm higher, mouth narrower) they are kept, so the answer is the one
// with the modes always kept.
TEST_F(StrangerVideo, IdentityModesAreKeptForAStrangerAndDroppedForTheRigsOwnFace) {
  const SolverModel& m = binding_->model();
  SolverConfig tested, without, always;
  for (SolverConfig* c : {&tested, &without, &always}) {
    c->smoothing.enabled = false;
    c->auto_neutral = false;
  }
  without.identity = false;
  always.identity_test = 0.0f;
  ContractionSolver s_tested, s_without, s_always;
  ASSERT_TRUE(s_tested.Init(m, tested).ok());
  ASSERT_TRUE(s_without.Init(m, without).ok());
  ASSERT_TRUE(s_always.Init(m, always).ok());
  std::vector<float> rest(m.num_muscles, 0.0f);
  auto max_difference = [&](const FaceState& a, const FaceState& b) {
    float d = 0.0f;
    for (int k = 0; k < m.num_muscles; ++k) {
      d = std::max(d, std::fabs(a.contraction[k] - b.contraction[k]) / (m.hi[k] - m.lo[k]));
    }
    return d;
  };
  unsigned seed = 5;
  // The stranger (Frame adds the shape; 0.3 px noise).
  const Landmarks stranger = Frame(rest.data(), 0.0, &seed);
  FaceState a, b, c;
  ASSERT_TRUE(s_tested.Solve(stranger, &a).ok());
  ASSERT_TRUE(s_without.Solve(stranger, &b).ok());
  ASSERT_TRUE(s_always.Solve(stranger, &c).ok());
  EXPECT_LT(max_difference(a, c), 1e-6f) << "the modes were dropped for the stranger";
  EXPECT_GT(max_difference(a, b), 0.05f) << "the modes made no difference to the stranger";
  // The rig's own face with an expression (at rest every contraction stays at rest either
  // way), 1 px noise.
  std::vector<float> expression(m.num_muscles, 0.0f), xyz(3 * m.num_points);
  const float* proto = rig_->expression_contractions(rig_->FindExpression("surprise"));
  for (int k = 0; k < m.num_muscles; ++k) expression[k] = 0.7f * proto[k];
  m.evaluate(m.evaluate_ctx, expression.data(), xyz.data(), nullptr);
  Landmarks own;
  own.count = 68;
  own.success = true;
  for (int k = 0; k < m.num_points; ++k) {
    const int li = m.landmark_index[k];
    if (li < 0) continue;
    seed = seed * 1664525u + 1013904223u;
    const float nx = 3.4641f * (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f);
    seed = seed * 1664525u + 1013904223u;
    const float ny = 3.4641f * (static_cast<float>(seed >> 8) / 16777216.0f - 0.5f);
    own.x_px[li] = 320.0f + 1.5f * xyz[3 * k] + nx;
    own.y_px[li] = 240.0f - 1.5f * xyz[3 * k + 1] + ny;
    own.confidence[li] = 1.0f;
  }
  s_tested.Reset();
  s_without.Reset();
  ASSERT_TRUE(s_tested.Solve(own, &a).ok());
  ASSERT_TRUE(s_without.Solve(own, &b).ok());
  EXPECT_LT(max_difference(a, b), 1e-6f) << "the modes were kept for the rig's own face";
}

TEST_F(StrangerVideo, CalibrationTakesPrecedenceOverTheAutomaticNeutral) {
  const SolverModel& m = binding_->model();
  ContractionSolver solver;
  ASSERT_TRUE(solver.Init(m, SolverConfig()).ok());
  std::vector<float> rest(m.num_muscles, 0.0f);
  unsigned seed = 11;
  std::vector<Landmarks> neutral;
  for (int f = 0; f < 10; ++f) neutral.push_back(Frame(rest.data(), f / 30.0, &seed));
  PersonCalibration cal;
  ASSERT_TRUE(solver.CalibrateNeutral(neutral.data(), 10, &cal).ok());
  ASSERT_TRUE(solver.SetCalibration(cal).ok());
  FaceState st;
  for (int f = 0; f < 150; ++f) {
    ASSERT_TRUE(solver.Solve(Frame(rest.data(), f / 30.0, &seed), &st).ok());
  }
  EXPECT_EQ(st.neutral_source, NeutralSource::kCalibrated);
  EXPECT_FLOAT_EQ(st.neutral_confidence, 1.0f);
  EXPECT_EQ(st.top_expression, -1);
}

// The fitted expression reading (expression_reading.h) was fitted for this rig, and reads
// the rig's own faces right: each prototype at full and at 65 % intensity as its own
// expression, the neutral as neutral, from the rig's neutral and from a calibrated one.
class DefaultRigReading : public DefaultRigAccuracy {
 protected:
  Landmarks Frame(const std::vector<float>& c) {
    const SolverModel& m = binding_->model();
    std::vector<float> xyz(3 * m.num_points);
    m.evaluate(m.evaluate_ctx, c.data(), xyz.data(), nullptr);
    Landmarks lm;
    lm.count = 68;
    lm.success = true;
    for (int k = 0; k < m.num_points; ++k) {
      const int li = m.landmark_index[k];
      if (li < 0) continue;
      lm.x_px[li] = 320.0f + 1.5f * xyz[3 * k];
      lm.y_px[li] = 240.0f - 1.5f * xyz[3 * k + 1];
      lm.confidence[li] = 1.0f;
    }
    return lm;
  }
  std::vector<float> Expression(const char* name, float intensity) {
    const int e = rig_->FindExpression(name);
    std::vector<float> c(rig_->num_muscles(), 0.0f);
    if (e < 0) return c;
    for (int m = 0; m < rig_->num_muscles(); ++m)
      c[m] = intensity * rig_->expression_contractions(e)[m];
    return c;
  }
  void ExpectReadsRight(ContractionSolver* solver, const char* what) {
    const char* const kNames[] = {"happiness", "sadness", "surprise", "anger", "disgust", "fear"};
    FaceState st;
    solver->Reset();
    ASSERT_TRUE(solver->Solve(Frame(Expression("neutral", 0.0f)), &st).ok());
    EXPECT_EQ(st.top_expression, -1) << what << ": the rig's neutral";
    for (const char* name : kNames) {
      for (float intensity : {1.0f, 0.65f}) {
        solver->Reset();
        ASSERT_TRUE(solver->Solve(Frame(Expression(name, intensity)), &st).ok());
        ASSERT_TRUE(st.valid);
        EXPECT_EQ(st.top_expression, rig_->FindExpression(name))
            << what << ": " << name << " at " << intensity << " read as " << st.top_expression;
      }
    }
  }
};

TEST_F(DefaultRigReading, TheCompiledInReadingMatchesTheDefaultRigOnly) {
  SolverModel m = binding_->model();
  int class_expression[kReadingClasses];
  ASSERT_TRUE(ExpressionReadingMatches(DefaultExpressionReading().key, m, class_expression));
  EXPECT_EQ(class_expression[0], -1);
  EXPECT_EQ(class_expression[1], rig_->FindExpression("happiness"));
  EXPECT_EQ(class_expression[6], rig_->FindExpression("fear"));
  // Another geometry (one brow point 1 mm higher) is another rig: no match.
  std::vector<float> moved(m.neutral_xyz, m.neutral_xyz + 3 * m.num_points);
  for (int k = 0; k < m.num_points; ++k) {
    if (m.landmark_index[k] == 19) moved[3 * k + 1] += 1.0f;
  }
  m.neutral_xyz = moved.data();
  EXPECT_FALSE(ExpressionReadingMatches(DefaultExpressionReading().key, m, class_expression));
}

TEST_F(DefaultRigReading, ReadsTheRigsOwnFacesFromTheRigsNeutral) {
  SolverConfig config;
  config.smoothing.enabled = false;
  config.auto_neutral = false;
  ContractionSolver solver;
  ASSERT_TRUE(solver.Init(binding_->model(), config).ok());
  ExpectReadsRight(&solver, "rig's neutral");
}

TEST_F(DefaultRigReading, ReadsTheRigsOwnFacesFromACalibratedNeutral) {
  SolverConfig config;
  config.smoothing.enabled = false;
  ContractionSolver solver;
  ASSERT_TRUE(solver.Init(binding_->model(), config).ok());
  const Landmarks neutral = Frame(Expression("neutral", 0.0f));
  PersonCalibration cal;
  ASSERT_TRUE(solver.CalibrateNeutral(&neutral, 1, &cal).ok());
  ASSERT_TRUE(solver.SetCalibration(cal).ok());
  ExpectReadsRight(&solver, "calibrated");
}

// The expression-informed prior (SolverConfig::expression_prior) against the plain one
// (expression_prior 1), on the rig's own faces with landmark noise, each frame cold.
class ExpressionPrior : public DefaultRigReading {
 protected:
  static uint32_t Seed() {  // MYOFACE_TEST_SEED replays a failure
    const char* env = std::getenv("MYOFACE_TEST_SEED");
    const uint32_t seed = env ? static_cast<uint32_t>(std::strtoul(env, nullptr, 10)) : 2026u;
    std::printf("seed %u\n", seed);
    return seed;
  }
  void SetUp() override {
    DefaultRigReading::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    SolverConfig config;
    config.smoothing.enabled = false;
    config.auto_neutral = false;
    ASSERT_LT(config.expression_prior, 1.0f) << "the informed prior is on by default";
    ASSERT_TRUE(informed_.Init(binding_->model(), config).ok());
    config.expression_prior = 1.0f;
    ASSERT_TRUE(plain_.Init(binding_->model(), config).ok());
  }
  Landmarks Noisy(const std::vector<float>& c, float sigma_px, std::mt19937* rng) {
    Landmarks lm = Frame(c);
    std::normal_distribution<float> noise(0.0f, sigma_px);
    for (int i = 0; i < lm.count; ++i) {
      if (lm.confidence[i] <= 0.0f) continue;
      lm.x_px[i] += noise(*rng);
      lm.y_px[i] += noise(*rng);
    }
    return lm;
  }
  // Normalised contraction of muscle m: its fraction of the range above rest (0..1).
  float Normalised(int m, float c) const {
    const SolverModel& model = binding_->model();
    const float rest = std::max(model.lo[m], std::min(model.hi[m], 0.0f));
    return std::max(0.0f, (c - rest) / (model.hi[m] - rest));
  }
  // `lm` solved cold by both solvers, each valid.
  void SolveBothCold(const Landmarks& lm, FaceState* a, FaceState* b) {
    plain_.Reset();
    informed_.Reset();
    ASSERT_TRUE(plain_.Solve(lm, a).ok());
    ASSERT_TRUE(informed_.Solve(lm, b).ok());
    ASSERT_TRUE(a->valid && b->valid);
  }
  ContractionSolver plain_, informed_;
};

TEST_F(ExpressionPrior, FiresAPrototypeMuscleThePlainPriorLeavesAtRest) {
  // Happiness at half its prototype, 0.7 px noise: orbicularis oculi (AU6) is truly at 25 %
  // of its range (the prototype's 0.25 of 0.5, read from the rig, not the solver), but its
  // landmark motion is small against the noise, and the plain prior's slope keeps it at
  // rest on many frames, as on the development photos. The reading reads happiness from
  // the displacements on every frame, so the informed prior lowers its rate: it fires
  // (>= 10 % of range) on a good share of the frames the plain prior left it at rest, and
  // its mean is closer to the truth. The reading (the plain solve's) is the same in both.
  const int oculi[2] = {rig_->FindMuscle("orbicularis_oculi_orbital_L"),
                        rig_->FindMuscle("orbicularis_oculi_orbital_R")};
  ASSERT_GE(oculi[0], 0);
  ASSERT_GE(oculi[1], 0);
  const std::vector<float> truth = Expression("happiness", 0.5f);
  const float true_level = Normalised(oculi[0], truth[oculi[0]]);
  ASSERT_NEAR(true_level, 0.25f, 1e-5f);
  std::mt19937 rng(Seed());
  constexpr int kFrames = 40;
  int resolved = 0, plain_fires = 0, informed_fires = 0, plain_rest = 0, woken = 0;
  double plain_error = 0.0, informed_error = 0.0;
  for (int f = 0; f < kFrames; ++f) {
    const Landmarks lm = Noisy(truth, 0.7f, &rng);
    FaceState a, b;
    ASSERT_NO_FATAL_FAILURE(SolveBothCold(lm, &a, &b));
    EXPECT_FALSE(plain_.last_stats().informed_resolve);
    resolved += informed_.last_stats().informed_resolve;
    EXPECT_EQ(a.top_expression, b.top_expression) << "frame " << f;
    for (int e = 0; e < a.num_expressions; ++e) {
      EXPECT_EQ(a.expression_weight[e], b.expression_weight[e]) << "frame " << f;
    }
    for (int m : oculi) {
      const float p = Normalised(m, a.contraction[m]), q = Normalised(m, b.contraction[m]);
      plain_fires += p >= 0.1f;
      informed_fires += q >= 0.1f;
      if (p < 0.1f) {
        ++plain_rest;
        woken += q >= 0.1f;
      }
      plain_error += std::fabs(p - true_level);
      informed_error += std::fabs(q - true_level);
    }
  }
  std::printf(
      "orbicularis oculi (truth %.2f of range), %d frames x 2 sides: fires %d (plain) vs %d "
      "(informed); of the %d the plain prior left at rest the informed fires %d; mean error "
      "%.3f vs %.3f; re-solved %d\n",
      true_level, kFrames, plain_fires, informed_fires, plain_rest, woken,
      plain_error / (2 * kFrames), informed_error / (2 * kFrames), resolved);
  EXPECT_GE(resolved, kFrames - 2) << "happiness at half its prototype should read";
  EXPECT_GE(plain_rest, kFrames / 4) << "the plain prior should leave it at rest often";
  EXPECT_GE(woken, plain_rest / 4);
  EXPECT_GE(informed_fires, plain_fires);
  EXPECT_LT(informed_error, plain_error);
}

TEST_F(ExpressionPrior, TheInformedResolveDoesNotAllocate) {
  // A cold frame that reads as an expression is solved twice; the second solve, like the
  // first, works in the buffers Init sized (the runtime path's contract). Then a
  // warm-started frame, which takes its rates from the previous frame's reading.
  if (!test::CountsMalloc()) GTEST_SKIP() << "malloc is not counted under ASan";
  std::mt19937 rng(Seed());
  const Landmarks first = Noisy(Expression("happiness", 0.6f), 0.5f, &rng);
  Landmarks second = Noisy(Expression("happiness", 0.62f), 0.5f, &rng);
  second.time_s = first.time_s + 1.0 / 30.0;
  auto state = std::make_unique<FaceState>();
  informed_.Reset();
  bool resolved = false;
  {
    test::AllocCounter counter;
    ASSERT_TRUE(informed_.Solve(first, state.get()).ok());
    resolved = informed_.last_stats().informed_resolve;
    ASSERT_TRUE(informed_.Solve(second, state.get()).ok());
    EXPECT_EQ(counter.count(), 0u) << counter.bytes() << " bytes";
  }
  EXPECT_TRUE(resolved) << "the cold happiness frame should be solved again";
  EXPECT_FALSE(informed_.last_stats().informed_resolve) << "a warm frame is solved once";
  EXPECT_TRUE(state->valid);
}

TEST_F(ExpressionPrior, OnlyAFaceThatReadsAsAnExpressionIsSolvedAgain) {
  // Tables of the rig's key that read every face as neutral (a large neutral bias): the
  // informed solver then never solves again and gives the plain solver's answer exactly;
  // with the compiled-in tables it solves the same happiness frame again. A set made for
  // another rig is refused.
  auto neutral = std::make_unique<ExpressionReadingSet>(DefaultExpressionReading());
  for (ExpressionReadingTable& t : neutral->table) {
    t = ExpressionReadingTable();
    t.bias[0] = 50.0f;
  }
  ASSERT_TRUE(informed_.SetExpressionReading(neutral.get()).ok());
  std::mt19937 rng(Seed());
  const Landmarks lm = Noisy(Expression("happiness", 0.6f), 0.5f, &rng);
  FaceState a, b;
  plain_.Reset();
  ASSERT_TRUE(plain_.Solve(lm, &a).ok());
  ASSERT_TRUE(informed_.Solve(lm, &b).ok());
  EXPECT_FALSE(informed_.last_stats().informed_resolve);
  for (int m = 0; m < a.num_muscles; ++m) EXPECT_EQ(a.contraction[m], b.contraction[m]) << m;
  ASSERT_TRUE(informed_.SetExpressionReading(nullptr).ok());
  ASSERT_TRUE(informed_.Solve(lm, &b).ok());
  EXPECT_TRUE(informed_.last_stats().informed_resolve);
  auto other = std::make_unique<ExpressionReadingSet>(DefaultExpressionReading());
  other->key.neutral_xy[0] += 1.0f;
  EXPECT_FALSE(informed_.SetExpressionReading(other.get()).ok());
}

TEST_F(ExpressionPrior, RandomMusclesDoNotFireOutsideThePrototypeRead) {
  // Random sparse contractions (each muscle active with p = 0.25, uniform up to its far
  // bound), frontal, 1 px noise: whatever expression the reading reads, the informed
  // prior lowers only that prototype's rates, so muscles at rest outside it fire (>= 10 %
  // of range) no more often than with the plain prior, and the contractions' error stays
  // within 0.2 % of range of the plain prior's.
  const SolverModel& m = binding_->model();
  const int M = m.num_muscles;
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  int resolved = 0, rest_outside = 0, fired_plain = 0, fired_informed = 0;
  int rest_inside = 0, inside_plain = 0, inside_informed = 0;
  double err_plain = 0.0, err_informed = 0.0;
  constexpr int kDraws = 150;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<float> truth(M, 0.0f);
    for (int k = 0; k < M; ++k) {
      const float rest = std::max(m.lo[k], std::min(m.hi[k], 0.0f));
      const float far = m.hi[k] - rest >= rest - m.lo[k] ? m.hi[k] : m.lo[k];
      truth[k] = u01(rng) < 0.25f ? rest + u01(rng) * (far - rest) : rest;
    }
    const Landmarks lm = Noisy(truth, 1.0f, &rng);
    FaceState a, b;
    ASSERT_NO_FATAL_FAILURE(SolveBothCold(lm, &a, &b));
    resolved += informed_.last_stats().informed_resolve;
    // The muscles of the prototype read (the reading is the plain solve's, the same in both).
    std::vector<bool> in_prototype(M, false);
    if (b.top_expression >= 0) {
      for (int k = 0; k < M; ++k) {
        const float rest = std::max(m.lo[k], std::min(m.hi[k], 0.0f));
        in_prototype[k] = m.expression_c[b.top_expression * M + k] != rest;
      }
    }
    for (int k = 0; k < M; ++k) {
      const float range = m.hi[k] - m.lo[k];
      err_plain += std::fabs(a.contraction[k] - truth[k]) / range;
      err_informed += std::fabs(b.contraction[k] - truth[k]) / range;
      const float rest = std::max(m.lo[k], std::min(m.hi[k], 0.0f));
      if (truth[k] != rest) continue;
      const bool pa = std::fabs(a.contraction[k] - rest) >=
                      0.1f * (m.hi[k] - rest > 0 ? m.hi[k] - rest : range);
      const bool pb = std::fabs(b.contraction[k] - rest) >=
                      0.1f * (m.hi[k] - rest > 0 ? m.hi[k] - rest : range);
      if (in_prototype[k]) {
        ++rest_inside;
        inside_plain += pa;
        inside_informed += pb;
      } else {
        ++rest_outside;
        fired_plain += pa;
        fired_informed += pb;
      }
    }
  }
  err_plain /= kDraws * M;
  err_informed /= kDraws * M;
  std::printf(
      "re-solved %d of %d draws; muscles at rest outside the prototype read: fired %d / %d "
      "(plain) vs %d (informed); inside it: %d / %d vs %d; MAE %.4f vs %.4f\n",
      resolved, kDraws, fired_plain, rest_outside, fired_informed, inside_plain, rest_inside,
      inside_informed, err_plain, err_informed);
  EXPECT_GT(resolved, kDraws / 4) << "random faces should often read as an expression";
  EXPECT_LE(fired_informed, fired_plain);
  EXPECT_LE(err_informed, err_plain + 0.002);
}

TEST_F(DefaultRigAccuracy, VideoOfJumpingFramesIsNoWorseThanColdSolves) {
  // Every frame a new random expression and head pose 1/30 s after the last (issue 15's
  // worst case): warm-started from the previous frame, its temporal prior and the sparsity
  // prior's weights pull towards the old face. The jump check solves such frames again
  // cold, so video must be within 0.3 % of range of the cold solves; without the check
  // (jump_tol 0) it is not, which shows these frames do jump.
  // The automatic neutral is off here: on video it learns the person's neutral from the
  // least expressive frames, which for the rig's own random frames can only add error
  // (its own tests are StrangerVideo's); this compares the warm start alone.
  const float tol = SolverConfig().jump_tol;
  for (float noise : {0.0f, 1.0f}) {
    const AccuracyResult cold = Eval(SolverMethod::kBoundedLeastSquares, noise, false, 100);
    const AccuracyResult video =
        Eval(SolverMethod::kBoundedLeastSquares, noise, false, 100, true, tol, false);
    const AccuracyResult unchecked =
        Eval(SolverMethod::kBoundedLeastSquares, noise, false, 100, true, 0.0f, false);
    EXPECT_EQ(video.invalid, 0);
    EXPECT_LE(video.contraction_mae, cold.contraction_mae + 0.003) << "noise " << noise;
    EXPECT_GT(unchecked.contraction_mae, cold.contraction_mae + 0.003) << "noise " << noise;
  }
}

TEST_F(DefaultRigAccuracy, TheAutomaticNeutralCostsNothingOnTheRigsOwnJumpingFrames) {
  // The same video with the automatic neutral on (the default): every pool sample is the
  // rig's own face with a random expression, so the pool's offset from the rig's neutral
  // is expression, different in every sample, and fails SolverConfig::auto_neutral_test;
  // the rig's neutral stays in use. Measured: no difference at all at sigma = 0 and 1 px
  // (with the plain pool median, 0.57 and 0.31 % of range).
  const float tol = SolverConfig().jump_tol;
  for (float noise : {0.0f, 1.0f}) {
    const AccuracyResult off =
        Eval(SolverMethod::kBoundedLeastSquares, noise, false, 100, true, tol, false);
    const AccuracyResult on =
        Eval(SolverMethod::kBoundedLeastSquares, noise, false, 100, true, tol, true);
    EXPECT_EQ(on.invalid, 0);
    EXPECT_LE(on.contraction_mae, off.contraction_mae + 0.001) << "noise " << noise;
  }
}

}  // namespace
}  // namespace myoface
