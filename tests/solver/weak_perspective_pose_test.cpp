// Weak-perspective pose fitting on a known point cloud: closed-form init, Gauss-Newton
// refinement from a perturbed start, the 2D similarity, and degenerate input.
#include "weak_perspective_pose.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace myoface::solver_detail {
namespace {

struct Cloud {
  std::vector<float> xyz, u, v, w;
  std::vector<int> idx;
  PoseFitInput input() const {
    PoseFitInput in;
    in.n = static_cast<int>(idx.size());
    in.point = idx.data();
    in.xyz = xyz.data();
    in.u = u.data();
    in.v = v.data();
    in.w = w.data();
    return in;
  }
};

Cloud MakeCloud(const Eigen::Matrix3f& R, float s, Eigen::Vector2f t, int n, bool planar) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> d(-50.0f, 50.0f);
  Cloud c;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f X(d(rng), d(rng), planar ? 0.0f : d(rng));
    for (int a = 0; a < 3; ++a) c.xyz.push_back(X[a]);
    const Eigen::Vector3f Y = R * X;
    c.u.push_back(s * Y.x() + t.x());
    c.v.push_back(s * Y.y() + t.y());
    c.w.push_back(1.0f);
    c.idx.push_back(i);
  }
  return c;
}

float AngleDeg(const Eigen::Matrix3f& a, const Eigen::Matrix3f& b) {
  return Eigen::AngleAxisf(a * b.transpose()).angle() * 57.29578f;
}

TEST(WeakPerspectivePose, AffineInitIsExactOnNoiseFreePoints) {
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(0.4f, Eigen::Vector3f(0.3f, 1.0f, 0.2f).normalized()).toRotationMatrix();
  const Cloud c = MakeCloud(R, 1.7f, Eigen::Vector2f(300, 200), 30, false);
  WeakPose pose;
  ASSERT_TRUE(FitAffinePose(c.input(), &pose));
  EXPECT_LT(AngleDeg(pose.R, R), 0.01f);
  EXPECT_NEAR(pose.s, 1.7f, 1e-4f);
  EXPECT_NEAR(pose.t.x(), 300.0f, 1e-2f);
  EXPECT_NEAR(pose.R.determinant(), 1.0f, 1e-5f);
}

TEST(WeakPerspectivePose, GaussNewtonConvergesFromAPerturbedStart) {
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(0.5f, Eigen::Vector3f(1.0f, 0.5f, -0.3f).normalized()).toRotationMatrix();
  const Cloud c = MakeCloud(R, 1.2f, Eigen::Vector2f(100, 50), 40, false);
  WeakPose pose;
  pose.R =
      Eigen::AngleAxisf(0.15f, Eigen::Vector3f::UnitY()).toRotationMatrix() * R;  // 8.6 deg off
  pose.s = 1.0f;
  pose.t = Eigen::Vector2f(90, 60);
  const float rms = RefinePose(c.input(), 8, &pose);
  EXPECT_LT(rms, 1e-2f);
  EXPECT_LT(AngleDeg(pose.R, R), 0.01f);
  EXPECT_NEAR(pose.s, 1.2f, 1e-4f);
}

TEST(WeakPerspectivePose, PlanarPointsAreRejectedByTheAffineInit) {
  const Cloud c = MakeCloud(Eigen::Matrix3f::Identity(), 1.0f, Eigen::Vector2f(0, 0), 20, true);
  WeakPose pose;
  EXPECT_FALSE(FitAffinePose(c.input(), &pose));
}

TEST(WeakPerspectivePose, SimilarityRecoversScaleRotationShift) {
  // u = s Rot(theta) (x, -y) + t with theta = 0.3, s = 2, t = (10, 20).
  Cloud c;
  const float pts[4][2] = {{0, 0}, {10, 0}, {0, 10}, {5, 7}};
  const float th = 0.3f, s = 2.0f;
  for (int i = 0; i < 4; ++i) {
    c.xyz.insert(c.xyz.end(), {pts[i][0], pts[i][1], 0.0f});
    const float x = pts[i][0], y = -pts[i][1];
    c.u.push_back(s * (std::cos(th) * x - std::sin(th) * y) + 10.0f);
    c.v.push_back(s * (std::sin(th) * x + std::cos(th) * y) + 20.0f);
    c.w.push_back(1.0f);
    c.idx.push_back(i);
  }
  float s_out = 0, th_out = 0;
  Eigen::Vector2f t;
  ASSERT_TRUE(FitSimilarity2d(c.input(), &s_out, &th_out, &t));
  EXPECT_NEAR(s_out, 2.0f, 1e-5f);
  EXPECT_NEAR(th_out, 0.3f, 1e-5f);
  EXPECT_NEAR(t.x(), 10.0f, 1e-4f);
  EXPECT_NEAR(t.y(), 20.0f, 1e-4f);
}

}  // namespace
}  // namespace myoface::solver_detail
