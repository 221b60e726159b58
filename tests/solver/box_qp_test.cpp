// BoxQp against an independent reference: for small random problems, enumerate every
// assignment of each variable to {lower bound, upper bound, free}, solve each with a
// dense LDLT in double precision, keep the feasible one with the lowest objective.
#include "box_qp.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace myoface::solver_detail {
namespace {

double Objective(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(H * x) - g.dot(x);
}

Eigen::VectorXd BruteForce(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                           const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(g.size());
  int combos = 1;
  for (int i = 0; i < n; ++i) combos *= 3;
  Eigen::VectorXd best;
  double best_f = INFINITY;
  for (int code = 0; code < combos; ++code) {
    Eigen::VectorXd x(n);
    std::vector<int> free;
    int c = code;
    for (int i = 0; i < n; ++i, c /= 3) {
      if (c % 3 == 0)
        x[i] = lo[i];
      else if (c % 3 == 1)
        x[i] = hi[i];
      else
        free.push_back(i);
    }
    if (!free.empty()) {
      const int nf = static_cast<int>(free.size());
      Eigen::MatrixXd Hf(nf, nf);
      Eigen::VectorXd r(nf);
      for (int a = 0; a < nf; ++a) {
        r[a] = g[free[a]];
        for (int j = 0; j < n; ++j) {
          if (std::find(free.begin(), free.end(), j) == free.end()) r[a] -= H(free[a], j) * x[j];
        }
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      }
      const Eigen::VectorXd xf = Hf.ldlt().solve(r);
      bool feasible = true;
      for (int a = 0; a < nf; ++a) {
        x[free[a]] = xf[a];
        feasible = feasible && xf[a] >= lo[free[a]] - 1e-12 && xf[a] <= hi[free[a]] + 1e-12;
      }
      if (!feasible) continue;
    }
    const double f = Objective(H, g, x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }
  return best;
}

TEST(BoxQp, MatchesExhaustiveActiveSetEnumeration) {
  std::mt19937 rng(424242);
  std::normal_distribution<double> gauss(0.0, 1.0);
  BoxQp qp;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 6;
    Eigen::MatrixXd B(n + 2, n);
    for (int i = 0; i < B.size(); ++i) B.data()[i] = gauss(rng);
    Eigen::MatrixXd H = B.transpose() * B + 0.05 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n), lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
      g[i] = 3.0 * gauss(rng);
      lo[i] = -0.5 - std::fabs(gauss(rng));
      hi[i] = 0.2 + std::fabs(gauss(rng));
    }
    if (trial % 5 == 0) hi[0] = INFINITY;  // one-sided variable
    const Eigen::VectorXd expected = BruteForce(H, g, lo, hi.cwiseMin(1e30));
    MatM Hf = H.cast<float>();
    VecM gf = g.cast<float>();
    float lof[kMaxUnknowns], hif[kMaxUnknowns];
    for (int i = 0; i < n; ++i) {
      lof[i] = static_cast<float>(lo[i]);
      hif[i] = static_cast<float>(hi[i]);
    }
    VecM x = VecM::Zero(n);
    if (trial % 2) x.setConstant(10.0f);  // warm start outside the box
    const BoxQp::Result r = qp.Solve(Hf, gf, lof, hif, &x, 100);
    ASSERT_TRUE(r.converged) << "trial " << trial;
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(x[i], expected[i], 2e-4 * (1.0 + std::fabs(expected[i])))
          << "trial " << trial << " i " << i;
      EXPECT_GE(x[i], lof[i]);
      EXPECT_LE(x[i], hif[i]);
    }
  }
}

TEST(BoxQp, HandWorkedTwoVariableCase) {
  // min 0.5 (x0^2 + x1^2) - (2 x0 - 1 x1), box [0,1]^2: unconstrained (2, -1) -> (1, 0).
  MatM H = MatM::Identity(2, 2);
  VecM g(2);
  g << 2.0f, -1.0f;
  const float lo[2] = {0.0f, 0.0f}, hi[2] = {1.0f, 1.0f};
  VecM x = VecM::Zero(2);
  BoxQp qp;
  ASSERT_TRUE(qp.Solve(H, g, lo, hi, &x, 20).converged);
  EXPECT_EQ(x[0], 1.0f);
  EXPECT_EQ(x[1], 0.0f);
}

TEST(BoxQp, CoupledCaseDiffersFromClamping) {
  // H = [[1, .9], [.9, 1]], g = (1.9, -0.5): unconstrained x = (5.26.., -5.23..); clamping
  // to [0, 1]^2 gives (1, 0); the true optimum is also on x1 = 0 but x0 = min(1.9, 1) = 1
  // ... with a wider box [0, 3] it is x0 = 1.9, x1 = 0, not the clamp (3, 0).
  MatM H(2, 2);
  H << 1.0f, 0.9f, 0.9f, 1.0f;
  VecM g(2);
  g << 1.9f, -0.5f;
  const float lo[2] = {0.0f, 0.0f}, hi[2] = {3.0f, 3.0f};
  VecM x = VecM::Zero(2);
  BoxQp qp;
  ASSERT_TRUE(qp.Solve(H, g, lo, hi, &x, 20).converged);
  EXPECT_NEAR(x[0], 1.9f, 1e-6f);
  EXPECT_EQ(x[1], 0.0f);
}

}  // namespace
}  // namespace myoface::solver_detail
