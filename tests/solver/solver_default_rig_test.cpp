// Accuracy on the project's default rig through the core's RigSolverBinding (the solver
// model the runtime really uses): issue 4's sigma = 0 recovery targets, and a loose
// version of the sigma = 1 px bound, with fixed seeds. The full table comes from
// `myoface eval-solver` (docs/solver.md).
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/runtime/arena.h"
#include "myoface/runtime/default_rig.h"
#include "myoface/runtime/rig_loader.h"
#include "myoface/runtime/rig_solver_binding.h"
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
    binding_buffer_.assign(RigSolverBinding::ArenaBytes(*rig_) + 256, 0);
    binding_arena_ = std::make_unique<Arena>(binding_buffer_.data(), binding_buffer_.size());
    binding_ = std::make_unique<RigSolverBinding>();
    const Status sb = binding_->Init(*rig_, binding_arena_.get());
    ASSERT_TRUE(sb.ok()) << sb.message();
  }

  AccuracyResult Eval(SolverMethod method, float noise, bool frontal, int draws) {
    SolverConfig config;
    config.method = method;
    AccuracyEvalConfig eval;
    eval.draws = draws;
    eval.seed = 2026;
    eval.noise_px = noise;
    eval.frontal = frontal;
    AccuracyResult r;
    const Status st = EvaluateSolverAccuracy(binding_->model(), config, eval, &r);
    EXPECT_TRUE(st.ok()) << st.message();
    std::printf("%s sigma=%.1f %s: MAE %.4f (max %.3f) pose %.3f deg (max %.3f) reproj %.3f px invalid %d\n",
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

TEST_F(DefaultRigAccuracy, LeastSquaresBeatsEq4) {
  for (float noise : {0.0f, 1.0f, 2.0f}) {
    const AccuracyResult lsq = Eval(SolverMethod::kBoundedLeastSquares, noise, false, 40);
    const AccuracyResult eq4 = Eval(SolverMethod::kPaperEq4, noise, false, 40);
    EXPECT_LT(lsq.contraction_mae, eq4.contraction_mae) << "noise " << noise;
  }
}

}  // namespace
}  // namespace myoface
