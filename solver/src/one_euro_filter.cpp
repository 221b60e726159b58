#include "myoface/solver/one_euro_filter.h"

#include <cmath>
#include "myoface/core/math_constants.h"

namespace myoface {
namespace {

// Smoothing factor of an exponential filter with the given cutoff at sampling interval dt:
// alpha = 1 / (1 + tau / dt), tau = 1 / (2 pi f_c)  (Casiez et al. 2012, eq. for alpha).
float Alpha(float cutoff_hz, float dt_s) {
  const float tau = 1.0f / (2.0f * kPiF * cutoff_hz);
  return 1.0f / (1.0f + tau / dt_s);
}

}  // namespace

void OneEuroFilter::Configure(float min_cutoff_hz, float beta, float d_cutoff_hz) {
  min_cutoff_ = min_cutoff_hz;
  beta_ = beta;
  d_cutoff_ = d_cutoff_hz;
}

float OneEuroFilter::Filter(float x, float dt_s) {
  if (!initialised_ || !(dt_s > 0.0f)) {
    if (!initialised_) {
      x_hat_ = x;
      dx_hat_ = 0.0f;
      initialised_ = true;
    }
    return x_hat_;
  }
  const float dx = (x - x_hat_) / dt_s;
  const float ad = Alpha(d_cutoff_, dt_s);
  dx_hat_ = ad * dx + (1.0f - ad) * dx_hat_;
  const float cutoff = min_cutoff_ + beta_ * std::fabs(dx_hat_);
  const float a = Alpha(cutoff, dt_s);
  x_hat_ = a * x + (1.0f - a) * x_hat_;
  return x_hat_;
}

}  // namespace myoface
