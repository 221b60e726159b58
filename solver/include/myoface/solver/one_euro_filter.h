#pragma once
// OneEuroFilter: the speed-adaptive low-pass filter of Casiez, Roussel & Vogel, "1 Euro
// Filter: A Simple Speed-based Low-pass Filter for Noisy Input in Interactive Systems",
// CHI 2012. An exponential smoother whose cutoff rises with the (smoothed) speed, so a
// still face does not jitter and a fast one does not lag. Each output is a convex
// combination of inputs, so a filtered contraction stays inside its range.

namespace myoface {

/// One scalar channel of the One Euro filter.
class OneEuroFilter {
 public:
  /// Sets the parameters (Hz and the speed coefficient); keeps the state.
  void Configure(float min_cutoff_hz, float beta, float d_cutoff_hz);
  /// Forgets the history; the next sample passes through unchanged.
  void Reset() { initialised_ = false; }
  /// Filters one sample taken dt_s seconds after the previous one (dt_s > 0).
  float Filter(float x, float dt_s);
  /// The last output (0 before the first sample).
  float value() const { return x_hat_; }

 private:
  float min_cutoff_ = 1.0f, beta_ = 0.0f, d_cutoff_ = 1.0f;
  bool initialised_ = false;
  float x_hat_ = 0.0f, dx_hat_ = 0.0f;
};

}  // namespace myoface
