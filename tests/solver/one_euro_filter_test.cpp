// One Euro filter against hand-computed values of Casiez et al.'s formulas.
#include "myoface/solver/one_euro_filter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace myoface {
namespace {

TEST(OneEuroFilter, FirstSamplePassesThrough) {
  OneEuroFilter f;
  f.Configure(1.0f, 0.0f, 1.0f);
  EXPECT_EQ(f.Filter(3.5f, 1.0f / 30), 3.5f);
}

TEST(OneEuroFilter, BetaZeroIsAFixedExponentialSmoother) {
  // tau = 1 / (2 pi 1 Hz) = 0.1591549; dt = 1/30: alpha = 1 / (1 + tau/dt) = 0.1731707.
  OneEuroFilter f;
  f.Configure(1.0f, 0.0f, 1.0f);
  f.Filter(0.0f, 1.0f / 30);
  EXPECT_NEAR(f.Filter(1.0f, 1.0f / 30), 0.1731707f, 1e-6f);
  // Next: a + a * (1 - a) = 0.3163533.
  EXPECT_NEAR(f.Filter(1.0f, 1.0f / 30), 0.3163533f, 1e-6f);
}

TEST(OneEuroFilter, SpeedRaisesTheCutoff) {
  // Step 0 -> 1 at 30 Hz, derivative cutoff 1 Hz: dx = 30, dx_hat = a * 30 = 5.195122;
  // beta = 1: cutoff = 6.195122 Hz, alpha = 0.5647449 (values computed with Python in double).
  OneEuroFilter f;
  f.Configure(1.0f, 1.0f, 1.0f);
  f.Filter(0.0f, 1.0f / 30);
  EXPECT_NEAR(f.Filter(1.0f, 1.0f / 30), 0.5647449f, 1e-5f);
}

TEST(OneEuroFilter, OutputStaysWithinTheInputRange) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> d(0.0f, 1.0f);
  OneEuroFilter f;
  f.Configure(0.5f, 2.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    const float y = f.Filter(d(rng), 1.0f / 60);
    ASSERT_GE(y, 0.0f);
    ASSERT_LE(y, 1.0f);
  }
}

TEST(OneEuroFilter, ResetForgetsHistory) {
  OneEuroFilter f;
  f.Configure(1.0f, 0.0f, 1.0f);
  f.Filter(0.0f, 0.1f);
  f.Filter(0.0f, 0.1f);
  f.Reset();
  EXPECT_EQ(f.Filter(7.0f, 0.1f), 7.0f);
}

}  // namespace
}  // namespace myoface
