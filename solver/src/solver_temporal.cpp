// The contraction solver's state between frames: the automatic neutral, the One Euro filters,
// the jump test that sends a poor warm start to a cold solve, holding and decaying the last
// valid state when a frame has no face.
#include "contraction_solver_impl.h"

namespace myoface {

void ContractionSolver::Impl::OfferAutoNeutral(double time_s) {
  const float* est = auto_neutral.estimate();
  for (int i = 0; i < 3 * L; ++i) auto_sample[i] = auto_active ? est[i] : 0.0f;
  for (int i = 0; i < n_used; ++i) {
    const Eigen::Vector3f o = BackProjectedOffset(i);
    for (int a = 0; a < 3; ++a) auto_sample[3 * used_point[i] + a] = o[a];
  }
  float expressive = 0.0f;
  for (int m = 0; m < M; ++m) expressive += std::fabs(c_out[m] - rest[m]) / range[m];
  // The estimate replaces the rig's neutral only while the pool supports it (ready()),
  // so the rig's neutral and its identity modes come back when it stops doing so.
  if (auto_neutral.Offer(time_s, auto_sample, expressive)) auto_active = auto_neutral.ready();
}

void ContractionSolver::Impl::ResetNeutral() {
  auto_neutral.Reset();
  auto_active = false;
}

void ContractionSolver::Impl::ResetTemporal() {
  has_prev = false;
  read_scale_valid = false;
  has_last_valid = false;
  has_last_time = false;
  filters_primed = false;
  for (int m = 0; m < M; ++m) filter_c[m].Reset();
  for (auto& f : filter_q) f.Reset();
  for (auto& f : filter_t) f.Reset();
  for (auto& f : filter_score) f.Reset();
  filter_s.Reset();
}

void ContractionSolver::Impl::ConfigureFilters() {
  const SmoothingConfig& s = config.smoothing;
  for (int m = 0; m < kMaxMuscles; ++m)
    filter_c[m].Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
  for (auto& f : filter_q) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
  for (auto& f : filter_t) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
  for (auto& f : filter_score) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
  filter_s.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
}

bool ContractionSolver::Impl::Jumped() const {
  const float tol = config.jump_tol;
  if (!(tol > 0.0f)) return false;
  for (int m = 0; m < M; ++m) {
    if (std::fabs(c_out[m] - prev_c[m]) > tol * range[m]) return true;
  }
  const Eigen::Quaternionf turn(pose.R * prev_pose.R.transpose());
  return Eigen::AngleAxisf(turn).angle() > tol ||
         std::fabs(pose.s - prev_pose.s) > tol * prev_pose.s;
}

void ContractionSolver::Impl::Hold(const Landmarks& lm, InvalidReason reason, FaceState* st) {
  if (has_last_valid) {
    *st = last_valid;
    const double age = lm.time_s - last_valid_time;
    float f = 1.0f;
    if (age > config.hold_time_s) {
      f = config.decay_time_s > 0.0f
              ? static_cast<float>(1.0 - (age - config.hold_time_s) / config.decay_time_s)
              : 0.0f;
      f = std::max(0.0f, std::min(1.0f, f));
    }
    for (int m = 0; m < M; ++m)
      st->contraction[m] = rest[m] + f * (last_valid.contraction[m] - rest[m]);
    for (int j = 0; j < kReadingFeatures; ++j) hold_scratch[j] = f * held_displacement[j];
    st->holding = true;
  } else {
    *st = FaceState();
    for (int m = 0; m < M; ++m) st->contraction[m] = rest[m];
    for (float& d : hold_scratch) d = 0.0f;
    st->num_muscles = M;
    st->holding = false;
  }
  st->frame = lm.frame;
  st->time_s = lm.time_s;
  st->valid = false;
  st->reason = reason;
  st->calibrated = calibration.has_neutral;
  FillNeutralSource(st);
  float held_score[kReadingClasses] = {};
  if (reading_active) ScoreReading(hold_scratch, held_score);
  FillDerived(held_score, st);
}

void ContractionSolver::Impl::Smooth(float dt, bool fresh) {
  if (fresh || !filters_primed) {
    for (int m = 0; m < M; ++m) filter_c[m].Reset();
    for (auto& f : filter_q) f.Reset();
    for (auto& f : filter_t) f.Reset();
    for (auto& f : filter_score) f.Reset();
    filter_s.Reset();
    filters_primed = true;
  }
  for (int m = 0; m < M; ++m) c_out[m] = filter_c[m].Filter(c_out[m], dt);
  if (reading_active) {
    // The reading's scores are linear in the displacements: smoothing its 7 scores costs
    // less than smoothing the 102 displacements and tracks them as closely.
    for (int c = 0; c < kReadingClasses; ++c) {
      if (Finite(score[c])) score[c] = filter_score[c].Filter(score[c], dt);
    }
  }
  Eigen::Quaternionf q(pose.R);
  // q and -q are the same rotation: keep the sign continuous so the filter does not
  // average across the double cover.
  if (q.w() * last_q[0] + q.x() * last_q[1] + q.y() * last_q[2] + q.z() * last_q[3] < 0.0f) {
    q.coeffs() = -q.coeffs();
  }
  const float qin[4] = {q.w(), q.x(), q.y(), q.z()};
  float qf[4];
  for (int i = 0; i < 4; ++i) qf[i] = filter_q[i].Filter(qin[i], dt);
  Eigen::Quaternionf qs(qf[0], qf[1], qf[2], qf[3]);
  if (qs.norm() > 1e-6f) {
    qs.normalize();
    pose.R = qs.toRotationMatrix();
    for (int i = 0; i < 4; ++i) last_q[i] = qf[i];
  }
  pose.t.x() = filter_t[0].Filter(pose.t.x(), dt);
  pose.t.y() = filter_t[1].Filter(pose.t.y(), dt);
  pose.s = filter_s.Filter(pose.s, dt);
}

}  // namespace myoface
