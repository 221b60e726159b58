// Bad input: every case is an invalid frame with its reason, the previous valid state is
// held (then decays to neutral), and no NaN leaves the solver.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "myoface/solver/contraction_solver.h"
#include "solver_test_frames.h"
#include "synthetic_face.h"

namespace myoface {
namespace {

using test::RenderFace;
using test::SyntheticFace;
using test::TruePose;
constexpr int kM = SyntheticFace::kMuscles;

void ExpectAllFinite(const FaceState& st) {
  const float* q = st.pose.quat_wxyz;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(q[i]));
  EXPECT_TRUE(std::isfinite(st.pose.yaw_deg) && std::isfinite(st.pose.pitch_deg) &&
              std::isfinite(st.pose.roll_deg));
  EXPECT_TRUE(std::isfinite(st.pose.tx_px) && std::isfinite(st.pose.ty_px) &&
              std::isfinite(st.pose.scale));
  EXPECT_TRUE(std::isfinite(st.residual_px));
  for (int m = 0; m < st.num_muscles; ++m) EXPECT_TRUE(std::isfinite(st.contraction[m])) << m;
  for (int e = 0; e < st.num_expressions; ++e)
    EXPECT_TRUE(std::isfinite(st.expression_weight[e])) << e;
  for (int a = 0; a < st.num_action_units; ++a) EXPECT_TRUE(std::isfinite(st.au_intensity[a])) << a;
  EXPECT_TRUE(std::isfinite(st.top_confidence));
  EXPECT_TRUE(std::isfinite(st.eye_closure_left) && std::isfinite(st.eye_closure_right) &&
              std::isfinite(st.jaw_open));
}

class BadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.smoothing.enabled = false;
    config_.hold_time_s = 0.5f;
    config_.decay_time_s = 1.0f;
    ASSERT_TRUE(solver_.Init(face_.model(), config_).ok());
    lm_ = std::make_unique<Landmarks>();
    st_ = std::make_unique<FaceState>();
    c_[3] = 0.8f;  // the valid frame shows this
    RenderFace(face_, c_, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
    good_ = *lm_;
    lm_->time_s = 10.0;
    ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
    ASSERT_TRUE(st_->valid);
    ASSERT_NEAR(st_->contraction[3], 0.8f, 1e-3f);
    *lm_ = good_;
    lm_->time_s = 10.1;
  }

  // Solves the current *lm_ and checks the generic invalid-frame contract.
  void ExpectInvalid(InvalidReason reason) {
    ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
    EXPECT_FALSE(st_->valid);
    EXPECT_EQ(st_->reason, reason) << InvalidReasonName(st_->reason);
    EXPECT_TRUE(st_->holding);
    EXPECT_NEAR(st_->contraction[3], 0.8f, 1e-3f);  // held within hold_time
    ExpectAllFinite(*st_);
  }

  SyntheticFace face_;
  SolverConfig config_;
  ContractionSolver solver_;
  std::unique_ptr<Landmarks> lm_;
  std::unique_ptr<FaceState> st_;
  Landmarks good_;
  float c_[kM] = {};
};

TEST_F(BadInputTest, NanLandmark) {
  lm_->x_px[33] = NAN;
  ExpectInvalid(InvalidReason::kNonFiniteLandmarks);
}

TEST_F(BadInputTest, InfLandmark) {
  lm_->y_px[48] = INFINITY;
  ExpectInvalid(InvalidReason::kNonFiniteLandmarks);
}

TEST_F(BadInputTest, NanConfidence) {
  lm_->confidence[10] = NAN;
  ExpectInvalid(InvalidReason::kNonFiniteLandmarks);
}

TEST_F(BadInputTest, MissingPointsWithZeroConfidenceAreSkippedNotInvalid) {
  for (int k : {0, 1, 2, 60, 61}) {
    lm_->x_px[k] = NAN;
    lm_->y_px[k] = NAN;
    lm_->confidence[k] = 0.0f;
  }
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_TRUE(st_->valid);
  EXPECT_NEAR(st_->contraction[3], 0.8f, 5e-3f);
}

TEST_F(BadInputTest, TooFewValidLandmarks) {
  for (int k = config_.min_valid_landmarks - 1; k < 68; ++k) lm_->confidence[k] = 0.0f;
  ExpectInvalid(InvalidReason::kTooFewLandmarks);
}

TEST_F(BadInputTest, AllLandmarksAtOnePoint) {
  for (int k = 0; k < 68; ++k) {
    lm_->x_px[k] = 300.0f;
    lm_->y_px[k] = 200.0f;
  }
  ExpectInvalid(InvalidReason::kDegenerateLandmarks);
}

TEST_F(BadInputTest, ZeroSizeFace) {
  // The face shrunk to 2 px across (a detector glitch): below min_face_size_px.
  for (int k = 0; k < 68; ++k) {
    lm_->x_px[k] = 320.0f + (lm_->x_px[k] - 320.0f) * 0.01f;
    lm_->y_px[k] = 240.0f + (lm_->y_px[k] - 240.0f) * 0.01f;
  }
  ExpectInvalid(InvalidReason::kDegenerateLandmarks);
}

TEST_F(BadInputTest, CollinearLandmarks) {
  for (int k = 0; k < 68; ++k) lm_->y_px[k] = 0.5f * lm_->x_px[k];
  ExpectInvalid(InvalidReason::kDegenerateLandmarks);
}

TEST_F(BadInputTest, CountMismatch) {
  lm_->count = 67;
  ExpectInvalid(InvalidReason::kCountMismatch);
  lm_->count = 98;
  ExpectInvalid(InvalidReason::kCountMismatch);
}

TEST_F(BadInputTest, NoFace) {
  lm_->success = false;
  ExpectInvalid(InvalidReason::kNoFace);
}

TEST_F(BadInputTest, HeldStateDecaysToNeutralAfterHoldTime) {
  lm_->success = false;
  // Valid frame at t = 10; hold 0.5 s, then linear decay over 1 s.
  lm_->time_s = 10.4;
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_NEAR(st_->contraction[3], 0.8f, 1e-4f);
  lm_->time_s = 11.0;  // halfway through the decay
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_NEAR(st_->contraction[3], 0.4f, 1e-3f);
  EXPECT_TRUE(st_->holding);
  lm_->time_s = 12.0;  // past hold + decay: neutral
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  for (int m = 0; m < kM; ++m) EXPECT_NEAR(st_->contraction[m], 0.0f, 1e-6f) << m;
  EXPECT_EQ(st_->top_expression, -1);
  ExpectAllFinite(*st_);
  // A valid frame after the gap starts afresh (no pull towards the old state).
  float rest[kM] = {};
  RenderFace(face_, rest, TruePose(), nullptr, 0.0f, nullptr, lm_.get());
  lm_->time_s = 12.1;
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  EXPECT_TRUE(st_->valid);
  EXPECT_FALSE(st_->holding);
  EXPECT_NEAR(st_->contraction[3], 0.0f, 1e-3f);
}

TEST_F(BadInputTest, InvalidFirstFrameGivesNeutralNotGarbage) {
  ContractionSolver fresh;
  ASSERT_TRUE(fresh.Init(face_.model(), config_).ok());
  lm_->x_px[5] = NAN;
  ASSERT_TRUE(fresh.Solve(*lm_, st_.get()).ok());
  EXPECT_FALSE(st_->valid);
  EXPECT_FALSE(st_->holding);
  EXPECT_EQ(st_->reason, InvalidReason::kNonFiniteLandmarks);
  EXPECT_EQ(st_->num_muscles, kM);
  for (int m = 0; m < kM; ++m) EXPECT_EQ(st_->contraction[m], 0.0f);
  ExpectAllFinite(*st_);
}

TEST_F(BadInputTest, HugeCoordinatesNeverProduceNan) {
  for (int k = 0; k < 68; ++k) {
    lm_->x_px[k] = good_.x_px[k] * 1e18f;
    lm_->y_px[k] = good_.y_px[k] * 1e18f;
  }
  ASSERT_TRUE(solver_.Solve(*lm_, st_.get()).ok());
  ExpectAllFinite(*st_);
  for (int m = 0; m < kM; ++m) {
    EXPECT_GE(st_->contraction[m], face_.model().lo[m]);
    EXPECT_LE(st_->contraction[m], face_.model().hi[m]);
  }
}

}  // namespace
}  // namespace myoface
