// The person's calibration: setting and clearing it, the neutral from frames (robust, two
// passes), the automatic estimate, and the per-muscle gains from labelled expressions.
#include "contraction_solver_impl.h"

namespace myoface {

Status ContractionSolver::SetCalibration(const PersonCalibration& cal) {
  if (!impl_)
    return Status::Error(StatusCode::kInvalidArgument, "solver: SetCalibration before Init");
  Impl& s = *impl_;
  if (cal.num_points != s.L || cal.num_muscles != s.M) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration is for %d points / %d muscles, the rig has %d / %d",
                         cal.num_points, cal.num_muscles, s.L, s.M);
  }
  for (int i = 0; i < 3 * s.L; ++i) {
    if (cal.has_neutral && !Finite(cal.neutral_offset[i])) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "calibration: neutral_offset[%d] is not finite", i);
    }
  }
  for (int m = 0; m < s.M; ++m) {
    if (cal.has_gains && (!Finite(cal.gain[m]) || !(cal.gain[m] > 0.0f))) {
      return Status::Error(StatusCode::kInvalidArgument, "calibration: gain[%d] = %g must be > 0",
                           m, static_cast<double>(cal.gain[m]));
    }
  }
  s.calibration = cal;
  for (int m = 0; m < s.M; ++m) s.gain[m] = cal.has_gains ? cal.gain[m] : 1.0f;
  s.ResetTemporal();
  s.ResetNeutral();
  return Status::Ok();
}

void ContractionSolver::ClearCalibration() {
  if (!impl_) return;
  Impl& s = *impl_;
  s.calibration = PersonCalibration();
  s.calibration.num_points = s.L;
  s.calibration.num_muscles = s.M;
  for (int m = 0; m < kMaxMuscles; ++m) s.calibration.gain[m] = 1.0f;
  for (int m = 0; m < s.M; ++m) s.gain[m] = 1.0f;
  s.ResetTemporal();
  s.ResetNeutral();
}

Status ContractionSolver::CalibrateNeutral(const Landmarks* frames, int num_frames,
                                           PersonCalibration* out) {
  if (!impl_)
    return Status::Error(StatusCode::kInvalidArgument, "solver: CalibrateNeutral before Init");
  if (!frames || num_frames < 1 || !out) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "CalibrateNeutral: need frames (got %d) and an output", num_frames);
  }
  Impl& s = *impl_;
  const PersonCalibration saved = s.calibration;
  // Offsets so far (pass 0: none), refined by a second pass that fits the pose to the
  // person's neutral rather than to the model's.
  std::vector<float> offset(3 * s.L, 0.0f);
  std::vector<float> samples;
  std::vector<float> column;
  int used_frames = 0;
  for (int pass = 0; pass < 2; ++pass) {
    s.calibration.has_neutral = true;
    for (int i = 0; i < 3 * s.L; ++i) s.calibration.neutral_offset[i] = offset[i];
    samples.assign(static_cast<size_t>(num_frames) * 3 * s.L, NAN);
    used_frames = 0;
    for (int f = 0; f < num_frames; ++f) {
      if (s.Gather(frames[f]) != InvalidReason::kNone) continue;
      s.Evaluate(s.rest, false);
      WeakPose pose;
      if (!solver_detail::FitAffinePose(s.PoseInput(s.w_pose), &pose)) continue;
      solver_detail::RefinePose(s.PoseInput(s.w_pose), 10, &pose);
      for (int i = 0; i < s.n_used; ++i) {
        const int k = s.used_point[i];
        const float* X = s.xyz + 3 * k;
        const Eigen::Vector3f Y = pose.R * Eigen::Vector3f(X[0], X[1], X[2]);
        const float ru = (s.u[i] - (pose.s * Y.x() + pose.t.x())) / pose.s;
        const float rv = (s.v[i] - (pose.s * Y.y() + pose.t.y())) / pose.s;
        // Back into model axes within the image plane (depth is not observable).
        const Eigen::Vector3f o = pose.R.row(0).transpose() * ru + pose.R.row(1).transpose() * rv;
        for (int a = 0; a < 3; ++a) samples[(static_cast<size_t>(f) * s.L + k) * 3 + a] = o[a];
      }
      ++used_frames;
    }
    if (used_frames == 0) break;
    // Per-coordinate median: robust to blinks and tracker glitches in a few frames.
    for (int i = 0; i < 3 * s.L; ++i) {
      column.clear();
      for (int f = 0; f < num_frames; ++f) {
        const float x = samples[static_cast<size_t>(f) * 3 * s.L + i];
        if (Finite(x)) column.push_back(x);
      }
      if (column.empty()) continue;
      const size_t mid = column.size() / 2;
      std::nth_element(column.begin(), column.begin() + mid, column.end());
      float med = column[mid];
      if (column.size() % 2 == 0) {
        med = 0.5f * (med + *std::max_element(column.begin(), column.begin() + mid));
      }
      offset[i] += med;
    }
  }
  s.calibration = saved;
  if (used_frames == 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "CalibrateNeutral: none of the %d frames is usable", num_frames);
  }
  out->num_points = s.L;
  out->num_muscles = s.M;
  out->has_neutral = true;
  out->neutral_frames = used_frames;
  for (int i = 0; i < 3 * s.L; ++i) out->neutral_offset[i] = offset[i];
  if (!out->has_gains) {
    for (int m = 0; m < kMaxMuscles; ++m) out->gain[m] = 1.0f;
  }
  return Status::Ok();
}

Status ContractionSolver::EstimateNeutral(const Landmarks* frames, int num_frames,
                                          PersonCalibration* out) {
  if (!impl_)
    return Status::Error(StatusCode::kInvalidArgument, "solver: EstimateNeutral before Init");
  if (!frames || num_frames < 1 || !out) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "EstimateNeutral: need frames (got %d) and an output", num_frames);
  }
  Impl& s = *impl_;
  // How expressive each frame reads with the neutral in use: identity differences add
  // about the same to every frame of the person, so the ranking still finds the frames
  // with least expression.
  std::vector<std::pair<float, int>> score;
  for (int f = 0; f < num_frames; ++f) {
    if (s.SolveFrame(frames[f], false) != InvalidReason::kNone) continue;
    float sum = 0.0f;
    for (int m = 0; m < s.M; ++m) sum += std::fabs(s.c_out[m] - s.rest[m]) / s.range[m];
    score.emplace_back(sum, f);
  }
  if (score.empty()) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "EstimateNeutral: none of the %d frames could be solved", num_frames);
  }
  std::sort(score.begin(), score.end());
  const size_t keep =
      std::max<size_t>(1, static_cast<size_t>(kAutoNeutralShare * score.size() + 0.5f));
  std::vector<Landmarks> least;
  for (size_t i = 0; i < keep; ++i) least.push_back(frames[score[i].second]);
  return CalibrateNeutral(least.data(), static_cast<int>(least.size()), out);
}

Status ContractionSolver::CalibrateGains(const Landmarks* frames, const int* expression_index,
                                         int num_frames, PersonCalibration* cal) {
  if (!impl_)
    return Status::Error(StatusCode::kInvalidArgument, "solver: CalibrateGains before Init");
  if (!frames || !expression_index || num_frames < 1 || !cal) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "CalibrateGains: need frames (got %d), labels and a calibration",
                         num_frames);
  }
  Impl& s = *impl_;
  if (cal->num_points != s.L || cal->num_muscles != s.M) {
    return Status::Error(
        StatusCode::kInvalidArgument,
        "CalibrateGains: calibration is for %d points / %d muscles, rig has %d / %d",
        cal->num_points, cal->num_muscles, s.L, s.M);
  }
  const PersonCalibration saved = s.calibration;
  const SolverMethod saved_method = s.config.method;
  PersonCalibration unit = *cal;
  unit.has_gains = false;
  for (int m = 0; m < kMaxMuscles; ++m) unit.gain[m] = 1.0f;
  MYOFACE_RETURN_IF_ERROR(SetCalibration(unit));
  s.config.method = SolverMethod::kBoundedLeastSquares;
  double num[kMaxMuscles] = {}, den[kMaxMuscles] = {};
  int solved = 0;
  Status status;
  for (int f = 0; f < num_frames; ++f) {
    const int e = expression_index[f];
    if (e < 0 || e >= s.model.num_expressions) {
      status = Status::Error(StatusCode::kInvalidArgument,
                             "CalibrateGains: frame %d expression index %d not in 0..%d", f, e,
                             s.model.num_expressions - 1);
      break;
    }
    if (s.SolveFrame(frames[f], false) != InvalidReason::kNone) continue;
    const float* target = s.model.expression_c + e * s.M;
    for (int m = 0; m < s.M; ++m) {
      num[m] += static_cast<double>(target[m]) * s.c_out[m];
      den[m] += static_cast<double>(s.c_out[m]) * s.c_out[m];
    }
    ++solved;
  }
  s.config.method = saved_method;
  MYOFACE_RETURN_IF_ERROR(SetCalibration(saved));
  if (!status.ok()) return status;
  if (solved == 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "CalibrateGains: none of the %d frames could be solved", num_frames);
  }
  for (int m = 0; m < kMaxMuscles; ++m) cal->gain[m] = 1.0f;
  for (int m = 0; m < s.M; ++m) {
    // A muscle the posed frames barely moved (relative to its range) keeps gain 1.
    const double floor = 1e-4 * s.range[m] * s.range[m];
    if (den[m] > floor && num[m] > 0.0) {
      cal->gain[m] = std::max(s.config.min_gain,
                              std::min(s.config.max_gain, static_cast<float>(num[m] / den[m])));
    }
  }
  cal->has_gains = true;
  return Status::Ok();
}

}  // namespace myoface
