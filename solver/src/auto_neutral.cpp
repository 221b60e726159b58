#include "auto_neutral.h"

#include <algorithm>

namespace myoface::solver_detail {

void AutoNeutral::Init(int values, const Config& config) {
  config_ = config;
  values_ = std::min(values, kMaxLandmarks * 3);
  Reset();
}

void AutoNeutral::Reset() {
  count_ = 0;
  has_last_ = false;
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
  if (!ready()) return false;
  Recompute();
  return true;
}

void AutoNeutral::Recompute() {
  float column[kAutoNeutralPool];
  for (int v = 0; v < values_; ++v) {
    for (int i = 0; i < count_; ++i) column[i] = samples_[i][v];
    const int mid = count_ / 2;
    std::nth_element(column, column + mid, column + count_);
    float med = column[mid];
    if (count_ % 2 == 0) med = 0.5f * (med + *std::max_element(column, column + mid));
    estimate_[v] = med;
  }
}

}  // namespace myoface::solver_detail
