// The expression reading's fit and read (expression_reading.h) on data whose answer is
// known by construction: seven well-separated Gaussian clusters, and the key check.
#include "myoface/solver/expression_reading.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace myoface {
namespace {

unsigned Seed() {
  const char* env = std::getenv("MYOFACE_TEST_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 15u;
  std::printf("seed %u (MYOFACE_TEST_SEED)\n", seed);
  return seed;
}

float Uniform(unsigned* s) {
  *s = *s * 1664525u + 1013904223u;
  return static_cast<float>(*s >> 8) / 16777216.0f;
}

// Class c's mean: 2 units along feature 3c (and 3c+1 for odd c), so the classes sit on
// different axes; noise of sd 0.3 on every feature. `n` samples per class.
void MakeClusters(int n, unsigned* seed, std::vector<float>* x, std::vector<int>* y) {
  for (int c = 0; c < kReadingClasses; ++c) {
    for (int i = 0; i < n; ++i) {
      for (int f = 0; f < kReadingFeatures; ++f) {
        float v = 0.3f * 3.4641f * (Uniform(seed) - 0.5f);
        if (c > 0 && (f == 3 * c || (c % 2 == 1 && f == 3 * c + 1))) v += 2.0f;
        x->push_back(v);
      }
      y->push_back(c);
    }
  }
}

TEST(ExpressionReading, FitsSeparatedClustersAndReadsNewSamples) {
  unsigned seed = Seed();
  std::vector<float> x, xt;
  std::vector<int> y, yt;
  MakeClusters(20, &seed, &x, &y);
  MakeClusters(10, &seed, &xt, &yt);
  auto table = std::make_unique<ExpressionReadingTable>();
  const Status st =
      FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), 0.5f, table.get());
  ASSERT_TRUE(st.ok()) << st.message();
  int right = 0;
  for (size_t i = 0; i < yt.size(); ++i) {
    float w[kReadingClasses];
    ReadExpression(*table, xt.data() + i * kReadingFeatures, w);
    float sum = 0.0f;
    int best = 0;
    for (int c = 0; c < kReadingClasses; ++c) {
      EXPECT_GE(w[c], 0.0f);
      sum += w[c];
      if (w[c] > w[best]) best = c;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    right += best == yt[i];
  }
  // The clusters are 2 units apart against noise of 0.3: every new sample reads right.
  EXPECT_EQ(right, static_cast<int>(yt.size()));
  // The neutral cluster's centre (all zeros) reads neutral.
  std::vector<float> zero(kReadingFeatures, 0.0f);
  float w[kReadingClasses];
  ReadExpression(*table, zero.data(), w);
  EXPECT_GT(w[0], 0.9f);
}

TEST(ExpressionReading, NonFiniteFeaturesReadNeutral) {
  auto table = std::make_unique<ExpressionReadingTable>();
  table->weight[2][0] = 1.0f;
  std::vector<float> f(kReadingFeatures, 0.0f);
  f[0] = NAN;
  float w[kReadingClasses];
  ReadExpression(*table, f.data(), w);
  EXPECT_EQ(w[0], 1.0f);
  for (int c = 1; c < kReadingClasses; ++c) EXPECT_EQ(w[c], 0.0f);
}

TEST(ExpressionReading, FitRejectsAMissingClassABadLabelAndBadShrinkage) {
  unsigned seed = 3;
  std::vector<float> x;
  std::vector<int> y;
  MakeClusters(3, &seed, &x, &y);
  auto table = std::make_unique<ExpressionReadingTable>();
  // Drop the last class (fear).
  const int n = static_cast<int>(y.size()) - 3;
  Status st = FitExpressionReading(x.data(), y.data(), n, 0.5f, table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "fear"), nullptr) << st.message();
  y[0] = 9;
  st = FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), 0.5f, table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "label 9"), nullptr) << st.message();
  y[0] = 0;
  st = FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), 0.0f, table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "shrinkage"), nullptr) << st.message();
}

}  // namespace
}  // namespace myoface
