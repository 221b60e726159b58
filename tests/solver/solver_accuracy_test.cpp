// Accuracy on synthetic data made from the model itself (issue 4's targets, asserted on
// the synthetic face; the default rig's figures come from `myoface eval-solver`).
#include <cstdio>

#include <gtest/gtest.h>

#include "myoface/solver/solver_accuracy.h"
#include "synthetic_face.h"

namespace myoface {
namespace {

AccuracyResult RunEval(SolverMethod method, float noise, bool frontal, int draws = 100) {
  test::SyntheticFace face;
  SolverConfig config;
  config.method = method;
  AccuracyEvalConfig eval;
  eval.draws = draws;
  eval.seed = 12345;
  eval.noise_px = noise;
  eval.frontal = frontal;
  AccuracyResult r;
  const Status st = EvaluateSolverAccuracy(face.model(), config, eval, &r);
  EXPECT_TRUE(st.ok()) << st.message();
  std::printf(
      "%-4s sigma=%.1f %-8s MAE %.4f (max %.3f) pose %.3f deg (max %.3f) reproj %.3f px, residual "
      "%.3f px, invalid %d\n",
      SolverMethodName(method), noise, frontal ? "frontal" : "posed", r.contraction_mae,
      r.contraction_max, r.pose_error_deg, r.pose_error_max_deg, r.reprojection_px, r.residual_px,
      r.invalid);
  return r;
}

TEST(SolverAccuracy, NoiseFreeFrontalRecoversContractionsAndPose) {
  const AccuracyResult r = RunEval(SolverMethod::kBoundedLeastSquares, 0.0f, true);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.01);
  EXPECT_LT(r.pose_error_deg, 0.1);
}

TEST(SolverAccuracy, NoiseFreePosedRecoversContractionsAndPose) {
  const AccuracyResult r = RunEval(SolverMethod::kBoundedLeastSquares, 0.0f, false);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.01);
  EXPECT_LT(r.pose_error_deg, 0.1);
}

TEST(SolverAccuracy, OnePixelNoiseWithinLooseBound) {
  // Issue target: MAE <= 3 % of range, pose <= 1 deg. The synthetic face measures
  // 1.9 % / 0.41 deg with the sparsity prior (4.7 % without it: resting muscles pushed off
  // rest by the noise), so the bound is 3 % / 1 deg, fixed seed.
  const AccuracyResult r = RunEval(SolverMethod::kBoundedLeastSquares, 1.0f, false);
  EXPECT_EQ(r.invalid, 0);
  EXPECT_LT(r.contraction_mae, 0.03);
  EXPECT_LT(r.pose_error_deg, 1.0);
}

TEST(SolverAccuracy, LeastSquaresBeatsPaperEq4AtEveryNoiseLevel) {
  for (float noise : {0.0f, 0.5f, 1.0f, 2.0f}) {
    const AccuracyResult lsq = RunEval(SolverMethod::kBoundedLeastSquares, noise, false, 50);
    const AccuracyResult eq4 = RunEval(SolverMethod::kPaperEq4, noise, false, 50);
    EXPECT_LT(lsq.contraction_mae, eq4.contraction_mae) << "noise " << noise;
  }
}

}  // namespace
}  // namespace myoface
