#include "auto_neutral.h"

#include <algorithm>
#include <cmath>

namespace myoface::solver_detail {

void AutoNeutral::Init(int values, const Config& config) {
  config_ = config;
  values_ = std::min(values, kMaxLandmarks * 3);
  Reset();
}

void AutoNeutral::Reset() {
  count_ = 0;
  has_last_ = false;
  support_ = 0.0f;
  for (int i = 0; i < values_; ++i) estimate_[i] = 0.0f;
}

bool AutoNeutral::Offer(double time_s, const float* sample, float expressiveness) {
  if (has_last_ && time_s >= last_time_ && time_s - last_time_ < config_.sample_interval_s) {
    return false;
  }
  if (has_last_ && time_s < last_time_) {
    // Time went backwards (a new clip): the ages below would be meaningless.
    Reset();
  }
  has_last_ = true;
  last_time_ = time_s;
  int slot = count_;
  if (count_ == kAutoNeutralPool) {
    // Replace the most expressive sample once age is counted, if the new one is less so.
    slot = -1;
    float worst = expressiveness;
    for (int i = 0; i < kAutoNeutralPool; ++i) {
      const float aged = score_[i] + static_cast<float>(time_s - time_[i]) / config_.adapt_time_s;
      if (aged > worst) {
        worst = aged;
        slot = i;
      }
    }
    if (slot < 0) return false;
  } else {
    ++count_;
  }
  for (int i = 0; i < values_; ++i) samples_[slot][i] = sample[i];
  score_[slot] = expressiveness;
  time_[slot] = time_s;
  if (count_ < config_.min_samples) return false;
  Recompute();
  return true;
}

namespace {

// Median of x[0..n) (reorders x); the mean of the two middle values when n is even.
float MedianOf(float* x, int n) {
  const int mid = n / 2;
  std::nth_element(x, x + mid, x + n);
  float med = x[mid];
  if (n % 2 == 0) med = 0.5f * (med + *std::max_element(x, x + mid));
  return med;
}

}  // namespace

void AutoNeutral::Recompute() {
  // Each coordinate's median m has a standard error se = sqrt(pi / 2) * sigma / sqrt(n)
  // (a normal sample's), sigma = 1.4826 * MAD, robust to the expressive samples in the
  // pool. The estimate is m * (1 - se^2 / m^2)+: m^2 - se^2 estimates the true offset's
  // square without bias, so this is the plug-in Wiener (positive-part James-Stein) gain.
  // The test keeps m * (1 - (t se / m)^2)+ and support_ is the share of sum m^2 it keeps.
  // On the rig's own face every sample's offset is expression, different in each sample,
  // so the spread is as large as the median's offset and the test removes it (support <=
  // 0.15 measured); a person's shape is the same in every sample and passes (>= 0.61).
  const float se_per_mad = 1.2533f * 1.4826f / std::sqrt(static_cast<float>(count_));
  const float t2 = config_.test * config_.test;
  float column[kAutoNeutralPool];
  double kept = 0.0, total = 0.0;
  for (int v = 0; v < values_; ++v) {
    for (int i = 0; i < count_; ++i) column[i] = samples_[i][v];
    const float med = MedianOf(column, count_);
    for (int i = 0; i < count_; ++i) column[i] = std::fabs(samples_[i][v] - med);
    const float se = se_per_mad * MedianOf(column, count_);
    const float med2 = med * med;
    const float noise = med2 > 0.0f ? se * se / med2 : 1.0f;
    estimate_[v] = std::max(0.0f, 1.0f - noise) * med;
    kept += static_cast<double>(std::max(0.0f, 1.0f - t2 * noise)) * med2;
    total += med2;
  }
  support_ = total > 0.0 ? static_cast<float>(kept / total) : 0.0f;
}

}  // namespace myoface::solver_detail
