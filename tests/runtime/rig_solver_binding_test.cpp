// RigSolverBinding: the SolverModel fields, positions equal to the Deformer's, and the
// Jacobian (linear columns chained through rotations, rotation tangents) against central
// finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig_solver_binding.h"
#include "test_rigs.h"

namespace myoface {
namespace {

class BindingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    src_ = test::MakeAllKindsRig();
    loaded_ = test::CompileAndLoad(src_);
    ASSERT_NE(loaded_.rig, nullptr);
    buf_.resize(RigSolverBinding::ArenaBytes(*loaded_.rig) + Deformer::ArenaBytes(*loaded_.rig));
    arena_ = std::make_unique<Arena>(buf_.data(), buf_.size());
    const Status st = binding_.Init(*loaded_.rig, arena_.get());
    ASSERT_TRUE(st.ok()) << st.message();
    ASSERT_TRUE(deformer_.Init(*loaded_.rig, arena_.get()).ok());
  }
  RigSource src_;
  test::LoadedRig loaded_;
  std::vector<unsigned char> buf_;
  std::unique_ptr<Arena> arena_;
  RigSolverBinding binding_;
  Deformer deformer_;
};

TEST_F(BindingTest, ModelDescribesTheRig) {
  const SolverModel& m = binding_.model();
  ASSERT_EQ(m.num_points, 6);
  ASSERT_EQ(m.num_muscles, 6);
  const int ibug[6] = {30, 48, 54, 8, -1, 37};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(m.landmark_index[k], ibug[k]);
    EXPECT_FLOAT_EQ(m.rigid_weight[k], k == 0 ? 1.0f : 0.1f);
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(m.neutral_xyz[3 * k + a], src_.vertices[src_.feature_points[k].vertex][a]);
  }
  EXPECT_EQ(m.lo[5], -0.5f);
  EXPECT_EQ(m.hi[5], 1.5f);
  EXPECT_EQ(m.num_expressions, 3);
  EXPECT_EQ(m.neutral_expression, 0);
  EXPECT_FLOAT_EQ(m.expression_c[1 * 6 + 0], 0.8f);
  EXPECT_FLOAT_EQ(m.expression_c[2 * 6 + 4], 1.0f);
  // AUs in ascending order: 6 (geoface_R), 12 (linear_L + geoface_R), 23, 26, 45.
  ASSERT_EQ(m.num_action_units, 5);
  const int aus[5] = {6, 12, 23, 26, 45};
  for (int a = 0; a < 5; ++a) EXPECT_EQ(m.au_number[a], aus[a]);
  EXPECT_FLOAT_EQ(m.au_from_muscle[1 * 6 + 0], 0.5f);
  EXPECT_FLOAT_EQ(m.au_from_muscle[1 * 6 + 1], 0.5f);
  EXPECT_FLOAT_EQ(m.au_from_muscle[0 * 6 + 1], 1.0f);
  EXPECT_FLOAT_EQ(m.au_from_muscle[0 * 6 + 0], 0.0f);
  EXPECT_FLOAT_EQ(m.au_from_muscle[4 * 6 + 5], 1.0f);
  EXPECT_EQ(m.eye_close_muscle_left, 5);  // blink_L
  EXPECT_EQ(m.eye_close_muscle_right, -1);
  EXPECT_EQ(m.jaw_open_muscle, 4);  // the rotation with AU 26
}

TEST_F(BindingTest, PositionsEqualTheDeformedFeatureVertices) {
  const SolverModel& m = binding_.model();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> c(6), xyz(src_.vertices.size() * 3), fp(m.num_points * 3);
  for (int trial = 0; trial < 10; ++trial) {
    for (float& x : c) x = u(rng);
    ASSERT_TRUE(deformer_.Deform(c.data(), xyz.data()).ok());
    m.evaluate(m.evaluate_ctx, c.data(), fp.data(), nullptr);
    for (int k = 0; k < m.num_points; ++k)
      for (int a = 0; a < 3; ++a)
        ASSERT_NEAR(fp[3 * k + a], xyz[3 * src_.feature_points[k].vertex + a], 1e-5)
            << "point " << k;
  }
}

TEST_F(BindingTest, JacobianMatchesCentralDifferences) {
  const SolverModel& m = binding_.model();
  const int L = m.num_points, M = m.num_muscles;
  std::vector<float> J(L * 3 * M), xyz(L * 3), plus(L * 3), minus(L * 3);
  // Points that move under both a linear muscle and the jaw exercise the chain rule.
  const std::vector<std::vector<float>> points = {{0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f},
                                                  {0.6f, 0.3f, 0.8f, 0.9f, 0.7f, 0.4f},
                                                  {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.4f}};
  const float h = 1e-2f;
  bool chained = false;
  for (const auto& c0 : points) {
    m.evaluate(m.evaluate_ctx, c0.data(), xyz.data(), J.data());
    for (int mu = 0; mu < M; ++mu) {
      std::vector<float> cp = c0, cm = c0;
      cp[mu] += h;
      cm[mu] -= h;
      m.evaluate(m.evaluate_ctx, cp.data(), plus.data(), nullptr);
      m.evaluate(m.evaluate_ctx, cm.data(), minus.data(), nullptr);
      for (int r = 0; r < L * 3; ++r) {
        const double fd = (double(plus[r]) - minus[r]) / (2.0 * h);
        ASSERT_NEAR(J[r * M + mu], fd, 2e-4 + 1e-3 * std::fabs(fd))
            << "row " << r << " muscle " << mu;
      }
    }
    // mouth_left (point 1) moves with the sphincter (3) and the jaw (4): with the jaw open its
    // sphincter column is rotated, so it gains a component the table row does not have (y->z).
    if (c0[4] > 0.5f && std::fabs(J[(1 * 3 + 2) * M + 3]) > 1e-3f) chained = true;
  }
  EXPECT_TRUE(chained) << "the fixture should exercise the chain rule through the jaw";
}

TEST_F(BindingTest, EvaluateAllocatesNothing) {
  const SolverModel& m = binding_.model();
  std::vector<float> c(6, 0.5f), xyz(m.num_points * 3), J(m.num_points * 3 * 6);
  uint64_t n = 0;
  {
    test::AllocCounter counter;
    for (int i = 0; i < 10000; ++i) m.evaluate(m.evaluate_ctx, c.data(), xyz.data(), J.data());
    n = counter.count();
  }
  EXPECT_EQ(n, 0u);
}

TEST(Binding, ArenaTooSmallIsReportedAndLeavesTheArenaAlone) {
  const RigSource src = test::MakeAllKindsRig();
  test::LoadedRig l = test::CompileAndLoad(src);
  ASSERT_NE(l.rig, nullptr);
  std::vector<unsigned char> buf(64);
  Arena arena(buf.data(), buf.size());
  RigSolverBinding b;
  EXPECT_EQ(b.Init(*l.rig, &arena).code(), StatusCode::kOutOfMemory);
  EXPECT_EQ(arena.used(), 0u);
}

}  // namespace
}  // namespace myoface
