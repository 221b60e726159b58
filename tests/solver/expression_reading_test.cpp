// The expression reading's fit and read (expression_reading_fit.h, expression_reading.h) on
// data whose answer is known by construction: seven well-separated Gaussian clusters, and
// the key check.
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/expression_reading_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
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

class ExpressionReadingFit : public ::testing::TestWithParam<ReadingModel> {};

TEST_P(ExpressionReadingFit, FitsSeparatedClustersAndReadsNewSamples) {
  unsigned seed = Seed();
  std::vector<float> x, xt;
  std::vector<int> y, yt;
  MakeClusters(40, &seed, &x, &y);
  MakeClusters(10, &seed, &xt, &yt);
  auto table = std::make_unique<ExpressionReadingTable>();
  ReadingFitOptions fit;
  fit.model = GetParam();
  const Status st =
      FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), fit, table.get());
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
  // The clusters are 2 units apart against noise of 0.3 (but in 102 dimensions, most of
  // them noise, from 40 samples a class): nearly every new sample reads right.
  EXPECT_GE(right, static_cast<int>(yt.size()) - 2);
  // The neutral cluster's centre (all zeros) reads neutral.
  std::vector<float> zero(kReadingFeatures, 0.0f);
  float w[kReadingClasses];
  ReadExpression(*table, zero.data(), w);
  for (int c = 1; c < kReadingClasses; ++c) EXPECT_GT(w[0], w[c]) << c;
}

INSTANTIATE_TEST_SUITE_P(Models, ExpressionReadingFit,
                         ::testing::Values(ReadingModel::kLogistic, ReadingModel::kLda),
                         [](const ::testing::TestParamInfo<ReadingModel>& info) {
                           return std::string(ReadingModelName(info.param));
                         });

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

TEST(ExpressionReading, FitRejectsAMissingClassABadLabelAndBadRegularisation) {
  unsigned seed = 3;
  std::vector<float> x;
  std::vector<int> y;
  MakeClusters(3, &seed, &x, &y);
  auto table = std::make_unique<ExpressionReadingTable>();
  // Drop the last class (fear).
  const int n = static_cast<int>(y.size()) - 3;
  Status st = FitExpressionReading(x.data(), y.data(), n, ReadingFitOptions(), table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "fear"), nullptr) << st.message();
  y[0] = 9;
  st = FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), ReadingFitOptions(),
                            table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "label 9"), nullptr) << st.message();
  y[0] = 0;
  ReadingFitOptions bad;
  bad.model = ReadingModel::kLda;
  bad.shrinkage = 0.0f;
  st = FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), bad, table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "shrinkage"), nullptr) << st.message();
  bad.model = ReadingModel::kLogistic;
  bad.l2 = -1.0f;
  st = FitExpressionReading(x.data(), y.data(), static_cast<int>(y.size()), bad, table.get());
  EXPECT_FALSE(st.ok());
  EXPECT_NE(std::strstr(st.message(), "l2"), nullptr) << st.message();
}

// Labels drawn from softmax(score / T0) for random scores: the fitted temperature is T0
// (the cross-entropy's minimiser in expectation), within the sampling error of 4000 draws.
TEST(ExpressionReading, TemperatureRecoversTheOneTheLabelsWereDrawnWith) {
  unsigned seed = Seed();
  for (float t0 : {0.5f, 2.0f, 6.0f}) {
    std::vector<float> s;
    std::vector<int> y;
    for (int i = 0; i < 4000; ++i) {
      float p[kReadingClasses], sum = 0.0f;
      for (int c = 0; c < kReadingClasses; ++c) {
        s.push_back(12.0f * (Uniform(&seed) - 0.5f));
        p[c] = std::exp(s.back() / t0);
        sum += p[c];
      }
      float u = Uniform(&seed) * sum;
      int label = kReadingClasses - 1;
      for (int c = 0; c < kReadingClasses; ++c) {
        if (u < p[c]) {
          label = c;
          break;
        }
        u -= p[c];
      }
      y.push_back(label);
    }
    float t = 0.0f;
    ASSERT_TRUE(FitReadingTemperature(s.data(), y.data(), static_cast<int>(y.size()), &t).ok());
    EXPECT_NEAR(t, t0, 0.1f * t0) << "drawn at " << t0;
    // ScaleExpressionReading(t) turns a table's weights into softmax(score / t).
    ExpressionReadingTable table;
    for (int c = 0; c < kReadingClasses; ++c) {
      table.bias[c] = s[c];
      table.weight[c][0] = 0.5f * c;
    }
    ScaleExpressionReading(t, &table);
    float features[kReadingFeatures] = {1.0f};
    float score[kReadingClasses];
    ScoreExpression(table, features, score);
    for (int c = 0; c < kReadingClasses; ++c) EXPECT_NEAR(score[c], (s[c] + 0.5f * c) / t, 1e-4f);
  }
}

// At `t`: for `want` = 0 the median neutral weight of the neutral samples, else the median
// weight of class `want` over its samples read right.
float MedianRightWeight(const std::vector<float>& s, const std::vector<int>& y, int want, float t) {
  std::vector<float> w;
  for (size_t i = 0; i < y.size(); ++i) {
    const float* v = &s[i * kReadingClasses];
    int best = 0;
    for (int c = 1; c < kReadingClasses; ++c) {
      if (v[c] > v[best]) best = c;
    }
    if (y[i] != want || (want != 0 && best != want)) continue;
    float z = 0.0f;
    for (int c = 0; c < kReadingClasses; ++c) z += std::exp((v[c] - v[want]) / t);
    w.push_back(1.0f / z);
  }
  std::sort(w.begin(), w.end());
  return w.empty() ? 1.0f : w[w.size() / 2];
}

// Labels mostly unrelated to the scores make the unconstrained temperature large (weights
// near 1/7); with floors the temperature is the largest meeting them: met at t, missed
// 5 % above it.
TEST(ExpressionReading, TemperatureWithFloorsIsTheLargestMeetingThem) {
  unsigned seed = Seed();
  std::vector<float> s;
  std::vector<int> y;
  for (int i = 0; i < 701; ++i) {
    for (int c = 0; c < kReadingClasses; ++c) s.push_back(4.0f * Uniform(&seed));
    y.push_back(i % kReadingClasses);
    // Most neutral samples score highest as neutral (the neutral floor is over all of
    // them, so it needs that to be reachable).
    if (y.back() == 0) s[s.size() - kReadingClasses] += 3.0f;
  }
  float free_t = 0.0f, t = 0.0f;
  const int n = static_cast<int>(y.size());
  ASSERT_TRUE(FitReadingTemperature(s.data(), y.data(), n, &free_t).ok());
  ASSERT_TRUE(FitReadingTemperature(s.data(), y.data(), n, &t, 0.8f, 0.5f).ok());
  EXPECT_GT(free_t, 2.0f);
  EXPECT_LT(t, free_t);
  bool all = true, missed = false;
  for (int c = 0; c < kReadingClasses; ++c) {
    const float floor = c == 0 ? 0.8f : 0.5f;
    all = all && MedianRightWeight(s, y, c, t * 0.999f) >= floor;
    missed = missed || MedianRightWeight(s, y, c, t * 1.05f) < floor;
  }
  EXPECT_TRUE(all);
  EXPECT_TRUE(missed);
}

// With groups (people) the neutral floor holds for each group whose neutral samples mostly
// read neutral, not only pooled: two groups read surely and two less so meet a pooled
// median at a higher temperature than the per-group floor allows; a group whose neutral
// samples read as an expression is left out (its neutral weight falls with the temperature).
TEST(ExpressionReading, TemperatureNeutralFloorPerGroup) {
  std::vector<float> s;
  std::vector<int> y, g;
  // Neutral score margin over the six expressions per group; group 4 reads as fear.
  const float margin[5] = {8.0f, 8.0f, 2.0f, 3.0f, -2.0f};
  for (int group = 0; group < 5; ++group) {
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < kReadingClasses; ++c) {
        s.push_back(c == 0 ? margin[group] + 0.1f * k : (c == 6 && group == 4 ? 0.5f : 0.0f));
      }
      y.push_back(0);
      g.push_back(group);
    }
  }
  const int n = static_cast<int>(y.size());
  float pooled = 0.0f, grouped = 0.0f;
  ASSERT_TRUE(FitReadingTemperature(s.data(), y.data(), n, &pooled, 0.8f, 0.5f).ok());
  ASSERT_TRUE(FitReadingTemperature(s.data(), y.data(), n, &grouped, 0.8f, 0.5f, g.data()).ok());
  EXPECT_LT(grouped, pooled);
  for (int group = 0; group < 4; ++group) {
    std::vector<float> gs(s.begin() + group * 3 * kReadingClasses,
                          s.begin() + (group + 1) * 3 * kReadingClasses);
    std::vector<int> gy(3, 0);
    EXPECT_GE(MedianRightWeight(gs, gy, 0, grouped * 0.999f), 0.8f) << group;
  }
  // Met with a margin of 0 by the least sure group read neutral (group 2).
  std::vector<float> g2(s.begin() + 2 * 3 * kReadingClasses, s.begin() + 3 * 3 * kReadingClasses);
  EXPECT_LT(MedianRightWeight(g2, std::vector<int>(3, 0), 0, grouped * 1.05f), 0.8f);
}

TEST(ExpressionReading, TemperatureNeedsASampleWithAFiniteLabelledScore) {
  const float s[kReadingClasses] = {-INFINITY, 0, 0, 0, 0, 0, 0};
  const int y[1] = {0};
  float t = 0.0f;
  EXPECT_FALSE(FitReadingTemperature(s, y, 1, &t).ok());
}

}  // namespace
}  // namespace myoface
