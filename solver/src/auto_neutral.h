#pragma once
// AutoNeutral: a running, robust estimate of the person's neutral face on video, from the
// frames with least expression (after OpenFace 2.0's person-specific running median and
// OpenSeeFace's auto-ranging). Every `sample_interval_s` a valid frame offers its shape
// (the landmarks back-projected into model space at the frame's pose, minus the rig's
// neutral) with how expressive it read. A fixed pool keeps the least expressive samples,
// each one's expressiveness growing slowly with its age so the pool adapts; the neutral
// is the per-coordinate median of the pool. A held expression is more expressive than
// the neutral samples already kept, so it does not enter the pool until they have aged
// by `adapt_time_s` per unit of expressiveness. Fixed capacity, no allocation.
#include "myoface/core/limits.h"

namespace myoface::solver_detail {

/// Samples the pool keeps.
constexpr int kAutoNeutralPool = 24;

class AutoNeutral {
 public:
  struct Config {
    float sample_interval_s = 0.2f;  ///< At most one sample per interval.
    int min_samples = 10;            ///< Samples before the estimate is used (~2 s).
    float adapt_time_s = 30.0f;      ///< Age (s) that adds 1 to a sample's expressiveness.
  };

  /// `values` = 3 * points floats per sample.
  void Init(int values, const Config& config);
  void Reset();

  /// Offers a frame's sample; `expressiveness` >= 0 (sum of normalised contractions).
  /// Returns true when the estimate changed.
  bool Offer(double time_s, const float* sample, float expressiveness);

  /// True once the pool holds min_samples.
  bool ready() const { return count_ >= config_.min_samples; }
  /// 0..1: the share of the pool filled, 1 when full.
  float confidence() const { return static_cast<float>(count_) / kAutoNeutralPool; }
  /// The current neutral (offsets from the rig's neutral, model units), valid when ready().
  const float* estimate() const { return estimate_; }

 private:
  void Recompute();

  Config config_;
  int values_ = 0;
  int count_ = 0;
  bool has_last_ = false;
  double last_time_ = 0.0;
  float samples_[kAutoNeutralPool][kMaxLandmarks * 3] = {};
  float score_[kAutoNeutralPool] = {};
  double time_[kAutoNeutralPool] = {};
  float estimate_[kMaxLandmarks * 3] = {};
};

}  // namespace myoface::solver_detail
