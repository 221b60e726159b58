// ContractionSolver: the public calls, Solve() (one frame: gather, fit, hold or accept,
// smooth) and the frame's outputs (expression reading, action units, derived values). The
// other parts are in solver_init.cpp, solver_normal_equations.cpp, solver_temporal.cpp and
// solver_calibration.cpp, over the private state in contraction_solver_impl.h.
#include "contraction_solver_impl.h"

namespace myoface {

const char* SolverMethodName(SolverMethod method) {
  switch (method) {
    case SolverMethod::kBoundedLeastSquares:
      return "lsq";
    case SolverMethod::kPaperEq4:
      return "eq4";
  }
  return "unknown";
}

Eigen::Vector3f ContractionSolver::Impl::BackProjectedOffset(int i) const {
  const int k = used_point[i];
  const float inv_s = 1.0f / pose.s;
  const float ru = (u[i] - pose.t.x()) * inv_s, rv = (v[i] - pose.t.y()) * inv_s;
  const Eigen::Vector3f X0(model.neutral_xyz[3 * k], model.neutral_xyz[3 * k + 1],
                           model.neutral_xyz[3 * k + 2]);
  const Eigen::Vector3f Y = pose.R * X0;
  return pose.R.row(0).transpose() * (ru - Y.x()) + pose.R.row(1).transpose() * (rv - Y.y());
}

Eigen::Vector3f ContractionSolver::Impl::NeutralOffset(int k) const {
  Eigen::Vector3f o = Eigen::Vector3f::Zero();
  if (calibration.has_neutral) {
    for (int a = 0; a < 3; ++a) o[a] = calibration.neutral_offset[3 * k + a];
  } else if (auto_active) {
    for (int a = 0; a < 3; ++a) o[a] = auto_neutral.estimate()[3 * k + a];
  }
  return o;
}

void ContractionSolver::Impl::ComputeDisplacementFeatures() {
  for (float& d : displacement) d = 0.0f;
  if (!reading_ok) return;
  for (int i = 0; i < n_used; ++i) {
    const int j = reading_slot[used_point[i]];
    if (j < 0) continue;
    const Eigen::Vector3f d = BackProjectedOffset(i) - NeutralOffset(used_point[i]);
    displacement[2 * j] = d.x();
    displacement[2 * j + 1] = d.y();
  }
}

float ContractionSolver::Impl::Normalised(float c, float rest_value, float hi_value) {
  const float span = hi_value - rest_value;
  if (!(span > 0.0f)) return 0.0f;
  return std::max(0.0f, std::min(1.0f, (c - rest_value) / span));
}

void ContractionSolver::Impl::FillNeutralSource(FaceState* st) const {
  if (calibration.has_neutral) {
    st->neutral_source = NeutralSource::kCalibrated;
    st->neutral_confidence = 1.0f;
  } else if (auto_active) {
    st->neutral_source = NeutralSource::kAutomatic;
    st->neutral_confidence = auto_neutral.confidence();
  } else {
    st->neutral_source = NeutralSource::kModel;
    st->neutral_confidence = 0.0f;
  }
}

void ContractionSolver::Impl::ScoreReading(const float* d, float* out) const {
  const ReadingNeutral which = calibration.has_neutral ? ReadingNeutral::kCalibrated
                               : auto_active           ? ReadingNeutral::kAutomatic
                                                       : ReadingNeutral::kModel;
  ScoreExpression(reading_set->table[static_cast<int>(which)], d, out);
}

bool ContractionSolver::Impl::ReadExpressionPrior(const float* scores) {
  float w[kReadingClasses];
  ExpressionWeights(scores, w);
  int top = 0;
  for (int c = 1; c < kReadingClasses; ++c) top = w[c] > w[top] ? c : top;
  // The expected rate under the reading's posterior over the classes (the neutral class
  // and a muscle outside a prototype keep the plain rate, factor 1).
  const float drop = 1.0f - config.expression_prior;
  for (int m = 0; m < M; ++m) {
    float share[2] = {0.0f, 0.0f};
    for (int c = 1; c < kReadingClasses; ++c) {
      if (proto_side[c][m] != 0) share[proto_side[c][m] > 0 ? 0 : 1] += w[c];
    }
    for (int k = 0; k < 2; ++k) read_scale[k][m] = 1.0f - drop * std::min(1.0f, share[k]);
  }
  read_scale_valid = top != 0 && drop > 0.0f;
  return read_scale_valid;
}

void ContractionSolver::Impl::FillExpressions(const float* scores, FaceState* st) {
  st->num_expressions = model.num_expressions;
  if (!reading_active) {
    expressions.Fit(st->contraction, st->expression_weight, &st->top_expression,
                    &st->top_confidence);
    return;
  }
  float w[kReadingClasses];
  ExpressionWeights(scores, w);
  for (int e = 0; e < model.num_expressions; ++e) st->expression_weight[e] = 0.0f;
  st->top_expression = -1;
  st->top_confidence = w[0];
  for (int c = 1; c < kReadingClasses; ++c) {
    st->expression_weight[class_expression[c]] = w[c];
    if (w[c] > st->top_confidence) {
      st->top_confidence = w[c];
      st->top_expression = class_expression[c];
    }
  }
}

void ContractionSolver::Impl::FillDerived(const float* scores, FaceState* st) {
  const float* cc = st->contraction;
  FillExpressions(scores, st);
  st->num_action_units = model.num_action_units;
  for (int a = 0; a < model.num_action_units; ++a) {
    const float* share = model.au_from_muscle + a * M;
    float sum = 0.0f;
    for (int m = 0; m < M; ++m) {
      if (share[m] != 0.0f) sum += share[m] * Normalised(cc[m], rest[m], hi[m]);
    }
    st->au_number[a] = model.au_number[a];
    st->au_intensity[a] = std::max(0.0f, std::min(1.0f, sum));
  }
  auto scalar = [&](int m) { return m >= 0 ? Normalised(cc[m], rest[m], hi[m]) : 0.0f; };
  st->eye_closure_left = scalar(model.eye_close_muscle_left);
  st->eye_closure_right = scalar(model.eye_close_muscle_right);
  st->jaw_open = scalar(model.jaw_open_muscle);
}

ContractionSolver::ContractionSolver() = default;
ContractionSolver::~ContractionSolver() = default;
ContractionSolver::ContractionSolver(ContractionSolver&&) noexcept = default;
ContractionSolver& ContractionSolver::operator=(ContractionSolver&&) noexcept = default;

bool ContractionSolver::initialized() const { return impl_ != nullptr; }

const SolverConfig& ContractionSolver::config() const {
  static const SolverConfig kDefault;
  return impl_ ? impl_->config : kDefault;
}

int ContractionSolver::ExpressionFeatures(float* out, int capacity) const {
  if (!impl_) return 0;
  const Impl& s = *impl_;
  if (!s.reading_ok) return 0;
  if (!out || capacity < kReadingFeatures) return kReadingFeatures;
  for (int f = 0; f < kReadingFeatures; ++f) out[f] = s.held_displacement[f];
  return kReadingFeatures;
}

Status ContractionSolver::SetExpressionReading(const ExpressionReadingSet* set) {
  if (!impl_) {
    return Status::Error(StatusCode::kInvalidArgument, "solver: SetExpressionReading before Init");
  }
  Impl& s = *impl_;
  const ExpressionReadingSet* use = set ? set : &DefaultExpressionReading();
  int class_expression[kReadingClasses];
  const bool matches =
      s.reading_ok && ExpressionReadingMatches(use->key, s.model, class_expression);
  if (set && !matches) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "SetExpressionReading: the tables were not fitted for this rig (its "
                         "reading points or expression prototypes differ)");
  }
  s.reading_set = use;
  s.SetUpReading(matches ? class_expression : nullptr);
  s.ResetTemporal();
  return Status::Ok();
}

SolverStats ContractionSolver::last_stats() const { return impl_ ? impl_->stats : SolverStats(); }

const PersonCalibration& ContractionSolver::calibration() const {
  static const PersonCalibration kNone;
  return impl_ ? impl_->calibration : kNone;
}

void ContractionSolver::Reset() {
  if (!impl_) return;
  impl_->ResetTemporal();
  impl_->ResetNeutral();
  impl_->eyes.Reset();
}

Status ContractionSolver::Solve(const Landmarks& lm, FaceState* state) {
  if (!impl_) return Status::Error(StatusCode::kInvalidArgument, "solver: Solve before Init");
  if (!state) return Status::Error(StatusCode::kInvalidArgument, "solver: null FaceState");
  Impl& s = *impl_;
  // Time since the last frame (for the filter) and since the last valid one (hold/decay).
  float dt = s.config.default_frame_dt_s;
  if (s.has_last_time && lm.time_s > s.last_time) dt = static_cast<float>(lm.time_s - s.last_time);
  s.last_time = lm.time_s;
  s.has_last_time = true;
  const bool recent = s.has_last_valid && s.has_prev &&
                      (lm.time_s - s.last_valid_time) <= s.config.hold_time_s + 1e-9;
  if (!recent) s.read_scale_valid = false;  // no previous reading to warm-start the prior
  InvalidReason reason = s.SolveFrame(lm, recent);
  if (reason != InvalidReason::kNone) {
    s.read_scale_valid = false;
    s.Hold(lm, reason, state);
    return Status::Ok();
  }
  // The reading, from the landmarks' displacements at the solved pose (not from the
  // contractions). With the expression-informed prior, a cold frame where an expression
  // reads is solved once more with the rates it gives (a warm-started frame used the
  // previous frame's). The reading stays that of the plain solve.
  if (s.config.method == SolverMethod::kBoundedLeastSquares) s.ComputeDisplacementFeatures();
  if (s.reading_active) {
    s.ScoreReading(s.displacement, s.score);
    if (s.informed) {
      const bool cold = !recent || s.stats.cold_resolve;
      if (s.ReadExpressionPrior(s.score) && cold) {
        s.RefineWithExpressionPrior();
        s.residual_px = s.Residual();
      }
    }
  }
  // The unsmoothed solution is the next frame's prior and pose start.
  for (int m = 0; m < s.M; ++m) s.prev_c[m] = s.c_out[m];
  s.prev_pose = s.pose;
  s.prev_noise_var = s.noise_var;
  for (int j = 0; j < s.K; ++j) s.prev_identity[j] = s.identity[j];
  s.has_prev = true;
  if (s.config.auto_neutral && !s.calibration.has_neutral &&
      s.config.method == SolverMethod::kBoundedLeastSquares) {
    s.OfferAutoNeutral(lm.time_s);
  }
  if (s.config.smoothing.enabled) s.Smooth(dt, !recent);

  FaceState& st = *state;
  st = FaceState();
  st.frame = lm.frame;
  st.time_s = lm.time_s;
  st.valid = true;
  st.holding = false;
  st.reason = InvalidReason::kNone;
  st.calibrated = s.calibration.has_neutral;
  s.FillNeutralSource(&st);
  PoseToHeadPose(s.pose, &st.pose);
  st.residual_px = s.residual_px;
  st.num_muscles = s.M;
  for (int m = 0; m < s.M; ++m) st.contraction[m] = s.c_out[m];
  for (int j = 0; j < kReadingFeatures; ++j) s.held_displacement[j] = s.displacement[j];
  s.FillDerived(s.score, &st);
  s.eyes.Update(lm, dt, &st);
  s.last_valid = st;
  s.last_valid_time = lm.time_s;
  s.has_last_valid = true;
  return Status::Ok();
}

}  // namespace myoface
