#pragma once
// AutoNeutral: a running, robust estimate of the person's neutral face on video, from the
// frames with least expression (after OpenFace 2.0's person-specific running median and
// OpenSeeFace's auto-ranging). Every `sample_interval_s` a valid frame offers its shape
// (the landmarks back-projected into model space at the frame's pose, minus the rig's
// neutral) with how expressive it read. A fixed pool keeps the least expressive samples,
// each one's expressiveness growing slowly with its age so the pool adapts; the neutral
// is the per-coordinate median of the pool, shrunk towards the rig's neutral by its own
// standard error se (from the pool's median absolute deviation): m * (1 - se^2 / m^2)+,
// the plug-in Wiener gain. It replaces the rig's neutral only while the pool supports
// it: at least `min_support` of the median's offset (sum m^2) must survive a shrinkage
// at `test` standard errors, m * (1 - (test * se / m)^2)+ (a non-negative garrote).
// Below that the pool is explaining expression, which differs from sample to sample,
// not the person's shape, which is the same in every sample. A held expression is more
// expressive than the neutral samples already kept, so it does not enter the pool until
// they have aged by `adapt_time_s` per unit of expressiveness. Fixed capacity, no
// allocation.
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
    float test = 3.0f;               ///< SolverConfig::auto_neutral_test.
    float min_support = 0.25f;       ///< SolverConfig::auto_neutral_support.
  };

  /// `values` = 3 * points floats per sample.
  void Init(int values, const Config& config);
  void Reset();

  /// Offers a frame's sample; `expressiveness` >= 0 (sum of normalised contractions).
  /// Returns true when the estimate changed.
  bool Offer(double time_s, const float* sample, float expressiveness);

  /// True once the pool holds min_samples and supports its offset (support() >=
  /// min_support): the estimate should then replace the rig's neutral.
  bool ready() const { return count_ >= config_.min_samples && support_ >= config_.min_support; }
  /// 0..1: the share of the pool filled times support(), 1 when full and all supported.
  float confidence() const { return support_ * static_cast<float>(count_) / kAutoNeutralPool; }
  /// 0..1: the share of the pool median's offset from the rig's neutral (sum m^2) that the
  /// test's shrinkage keeps; 0 before min_samples.
  float support() const { return support_; }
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
  float support_ = 0.0f;
};

}  // namespace myoface::solver_detail
