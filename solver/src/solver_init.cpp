// The contraction solver's set-up: the config and model checks, and Init() with its model
// probes (Jacobian sparsity, curvature, eq. 4 directions, identity basis, reading slots).
#include "contraction_solver_impl.h"

namespace myoface {

namespace {

Status ValidateConfig(const SolverConfig& c) {
  auto bad = [](const char* field, double value, const char* want) {
    return Status::Error(StatusCode::kInvalidArgument, "solver config: %s = %g, must be %s", field,
                         value, want);
  };
  if (c.method != SolverMethod::kBoundedLeastSquares && c.method != SolverMethod::kPaperEq4) {
    return bad("method", static_cast<int>(c.method), "lsq (0) or eq4 (1)");
  }
  if (c.landmark_count < 1 || c.landmark_count > kMaxLandmarks)
    return bad("landmark_count", c.landmark_count, "1..kMaxLandmarks (128)");
  if (!(c.lambda >= 0.0f) || !Finite(c.lambda)) return bad("lambda", c.lambda, "finite and >= 0");
  if (!(c.mu >= 0.0f) || !Finite(c.mu)) return bad("mu", c.mu, "finite and >= 0");
  if (!(c.prior_noise_cap_px > 0.0f)) return bad("prior_noise_cap_px", c.prior_noise_cap_px, "> 0");
  if (!(c.expression_intensity > 0.0f) || !(c.expression_intensity <= 1.0f)) {
    return bad("expression_intensity", c.expression_intensity, "in (0, 1]");
  }
  if (!(c.identity_noise_floor > 0.0f) || !Finite(c.identity_noise_floor)) {
    return bad("identity_noise_floor", c.identity_noise_floor, "finite and > 0");
  }
  if (!Finite(c.identity_test)) return bad("identity_test", c.identity_test, "finite");
  if (!(c.auto_neutral_test >= 0.0f) || !Finite(c.auto_neutral_test))
    return bad("auto_neutral_test", c.auto_neutral_test, "finite and >= 0 (0 = no test)");
  if (!(c.auto_neutral_support >= 0.0f) || !(c.auto_neutral_support <= 1.0f))
    return bad("auto_neutral_support", c.auto_neutral_support, "in [0, 1]");
  if (!(c.sparsity >= 0.0f) || !Finite(c.sparsity))
    return bad("sparsity", c.sparsity, "finite and >= 0");
  if (!(c.reweight_eps >= 0.0f) || !Finite(c.reweight_eps))
    return bad("reweight_eps", c.reweight_eps, "finite and >= 0");
  if (!(c.expression_prior > 0.0f) || !(c.expression_prior <= 1.0f))
    return bad("expression_prior", c.expression_prior, "in (0, 1] (1 = off)");
  if (c.alternations < 1 || c.alternations > 20)
    return bad("alternations", c.alternations, "1..20");
  if (c.pose_iterations < 1 || c.pose_iterations > 50)
    return bad("pose_iterations", c.pose_iterations, "1..50");
  if (!(c.convergence_tol >= 0.0f) || !Finite(c.convergence_tol))
    return bad("convergence_tol", c.convergence_tol, "finite and >= 0");
  if (!(c.warm_step_tol >= 0.0f) || !Finite(c.warm_step_tol))
    return bad("warm_step_tol", c.warm_step_tol, "finite and >= 0");
  if (!Finite(c.jump_tol)) return bad("jump_tol", c.jump_tol, "finite (<= 0: no jump check)");
  if (c.qp_max_iterations < 1 || c.qp_max_iterations > 100000)
    return bad("qp_max_iterations", c.qp_max_iterations, "1..100000");
  if (c.min_valid_landmarks < 4)
    return bad("min_valid_landmarks", c.min_valid_landmarks, ">= 4 (the pose needs 4 points)");
  if (!(c.min_face_size_px > 0.0f) || !Finite(c.min_face_size_px))
    return bad("min_face_size_px", c.min_face_size_px, "> 0");
  if (!(c.hold_time_s >= 0.0f) || !Finite(c.hold_time_s))
    return bad("hold_time_s", c.hold_time_s, ">= 0");
  if (!(c.decay_time_s >= 0.0f) || !Finite(c.decay_time_s))
    return bad("decay_time_s", c.decay_time_s, ">= 0");
  if (!(c.default_frame_dt_s > 0.0f) || !Finite(c.default_frame_dt_s))
    return bad("default_frame_dt_s", c.default_frame_dt_s, "> 0");
  if (!(c.min_gain > 0.0f) || !(c.max_gain >= c.min_gain) || !Finite(c.max_gain))
    return bad("min_gain/max_gain", c.min_gain, "0 < min_gain <= max_gain");
  const SmoothingConfig& s = c.smoothing;
  if (!(s.min_cutoff_hz > 0.0f) || !Finite(s.min_cutoff_hz))
    return bad("smoothing.min_cutoff_hz", s.min_cutoff_hz, "> 0");
  if (!(s.beta >= 0.0f) || !Finite(s.beta)) return bad("smoothing.beta", s.beta, ">= 0");
  if (!(s.d_cutoff_hz > 0.0f) || !Finite(s.d_cutoff_hz))
    return bad("smoothing.d_cutoff_hz", s.d_cutoff_hz, "> 0");
  return Status::Ok();
}

Status ValidateModel(const SolverModel& m, const SolverConfig& config) {
  if (m.num_points < 1 || m.num_points > kMaxLandmarks) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: num_points = %d, must be 1..%d", m.num_points,
                         kMaxLandmarks);
  }
  if (m.num_muscles < 1 || m.num_muscles > kMaxMuscles) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: num_muscles = %d, must be 1..%d", m.num_muscles,
                         kMaxMuscles);
  }
  if (!m.landmark_index || !m.neutral_xyz || !m.lo || !m.hi || !m.evaluate) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: null %s",
                         !m.landmark_index ? "landmark_index"
                         : !m.neutral_xyz  ? "neutral_xyz"
                         : !m.lo           ? "lo"
                         : !m.hi           ? "hi"
                                           : "evaluate");
  }
  int mapped = 0;
  for (int k = 0; k < m.num_points; ++k) {
    const int li = m.landmark_index[k];
    if (li < -1 || li >= config.landmark_count) {
      return Status::Error(
          StatusCode::kInvalidArgument,
          "solver model: landmark_index[%d] = %d, must be -1..%d (landmark_count - 1)", k, li,
          config.landmark_count - 1);
    }
    if (li >= 0) ++mapped;
    for (int a = 0; a < 3; ++a) {
      if (!Finite(m.neutral_xyz[3 * k + a])) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "solver model: neutral_xyz[%d] is not finite", 3 * k + a);
      }
    }
    if (m.rigid_weight && (!Finite(m.rigid_weight[k]) || m.rigid_weight[k] < 0.0f)) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: rigid_weight[%d] = %g, must be finite and >= 0", k,
                           static_cast<double>(m.rigid_weight[k]));
    }
  }
  if (mapped < config.min_valid_landmarks) {
    return Status::Error(
        StatusCode::kInvalidArgument,
        "solver model: only %d feature points map to landmarks, config.min_valid_landmarks = %d",
        mapped, config.min_valid_landmarks);
  }
  for (int i = 0; i < m.num_muscles; ++i) {
    if (!Finite(m.lo[i]) || !Finite(m.hi[i]) || !(m.lo[i] < m.hi[i])) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: muscle %d range [%g, %g] must be finite with lo < hi", i,
                           static_cast<double>(m.lo[i]), static_cast<double>(m.hi[i]));
    }
  }
  if (m.num_expressions < 0 || m.num_expressions > kMaxExpressions ||
      (m.num_expressions > 0 && !m.expression_c)) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: num_expressions = %d (max %d) or null expression_c",
                         m.num_expressions, kMaxExpressions);
  }
  if (m.neutral_expression < -1 || m.neutral_expression >= m.num_expressions) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: neutral_expression = %d out of range",
                         m.neutral_expression);
  }
  for (int i = 0; i < m.num_expressions * m.num_muscles; ++i) {
    if (!Finite(m.expression_c[i])) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: expression %d muscle %d is not finite", i / m.num_muscles,
                           i % m.num_muscles);
    }
  }
  if (m.num_action_units < 0 || m.num_action_units > kMaxActionUnits ||
      (m.num_action_units > 0 && (!m.au_number || !m.au_from_muscle))) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: num_action_units = %d (max %d) or null AU arrays",
                         m.num_action_units, kMaxActionUnits);
  }
  for (int i = 0; i < m.num_action_units * m.num_muscles; ++i) {
    if (!Finite(m.au_from_muscle[i]) || m.au_from_muscle[i] < 0.0f) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: au_from_muscle[%d] must be finite and >= 0", i);
    }
  }
  const int specials[3] = {m.eye_close_muscle_left, m.eye_close_muscle_right, m.jaw_open_muscle};
  for (int s : specials) {
    if (s < -1 || s >= m.num_muscles) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: eye/jaw muscle index %d out of range", s);
    }
  }
  return Status::Ok();
}

}  // namespace

void ContractionSolver::Impl::SetUpReading(const int* class_expr) {
  reading_active = class_expr && config.fitted_expression_reading &&
                   config.method == SolverMethod::kBoundedLeastSquares;
  for (int c = 0; c < kReadingClasses; ++c) {
    class_expression[c] = class_expr ? class_expr[c] : -1;
    for (int m = 0; m < kMaxMuscles; ++m) proto_side[c][m] = 0;
    const int e = class_expression[c];
    if (!reading_active || e < 0) continue;
    const float* v = model.expression_c + e * M;
    for (int m = 0; m < M; ++m) proto_side[c][m] = v[m] > rest[m] ? 1 : v[m] < rest[m] ? -1 : 0;
  }
  // The expression-informed prior reads the fitted reading (the landmarks' displacements);
  // the prototype fit reads the contractions themselves, so it cannot inform their prior.
  informed = reading_active && config.expression_prior < 1.0f && config.sparsity > 0.0f;
  read_scale_valid = false;
}

Status ContractionSolver::Init(const SolverModel& model, const SolverConfig& config) {
  MYOFACE_RETURN_IF_ERROR(ValidateConfig(config));
  MYOFACE_RETURN_IF_ERROR(ValidateModel(model, config));
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.model = model;
  s.config = config;
  s.L = model.num_points;
  s.M = model.num_muscles;
  for (int m = 0; m < s.M; ++m) {
    s.lo[m] = model.lo[m];
    s.hi[m] = model.hi[m];
    s.range[m] = model.hi[m] - model.lo[m];
    s.rest[m] = std::max(model.lo[m], std::min(model.hi[m], 0.0f));
    s.l1_sign[m] = s.rest[m] == s.lo[m] ? 1.0f : s.rest[m] == s.hi[m] ? -1.0f : 0.0f;
    s.gain[m] = 1.0f;
    s.x_lo[m] = s.lo[m];
    s.x_hi[m] = s.hi[m];
  }
  for (int j = s.M; j < solver_detail::kMaxUnknowns; ++j) {
    s.x_lo[j] = -INFINITY;
    s.x_hi[j] = INFINITY;
  }
  solver_detail::BuildIdentityBasis(model, config.landmark_count, &s.identity_basis);
  s.K = s.identity_basis.num_modes;
  solver_detail::AutoNeutral::Config auto_config;
  auto_config.test = config.auto_neutral_test;
  auto_config.min_support = config.auto_neutral_support;
  s.auto_neutral.Init(3 * s.L, auto_config);
  s.reading_ok = config.landmark_count == kIbugPoints && ReadingSlots(model, s.reading_slot);
  s.reading_set = &DefaultExpressionReading();
  {
    int class_expression[kReadingClasses];
    const bool matches =
        s.reading_ok && ExpressionReadingMatches(s.reading_set->key, model, class_expression);
    s.SetUpReading(matches ? class_expression : nullptr);
  }
  for (int k = 0; k < s.L; ++k)
    s.rigid_weight[k] = model.rigid_weight ? model.rigid_weight[k] : 1.0f;
  s.calibration.num_points = s.L;
  s.calibration.num_muscles = s.M;
  for (int m = 0; m < kMaxMuscles; ++m) s.calibration.gain[m] = 1.0f;
  // Size every workspace to its maximum now, so no frame ever grows one.
  s.H.resize(solver_detail::kMaxUnknowns, solver_detail::kMaxUnknowns);
  s.g.resize(solver_detail::kMaxUnknowns);
  s.c.resize(solver_detail::kMaxUnknowns);
  s.expressions.Init(model, s.range, config.expression_intensity);
  MYOFACE_RETURN_IF_ERROR(s.eyes.Init(model, config.eyes));
  s.ConfigureFilters();
  // Jacobian sparsity: an entry counts as structurally non-zero if it is non-zero at rest,
  // at either bound or half-way; kinds whose support does not depend on c (all of the
  // rig's: linear displacement fields and weighted rotations) are captured exactly.
  {
    std::vector<unsigned char> used(static_cast<size_t>(s.L) * s.M, 0);
    float probe[kMaxMuscles];
    for (int p = 0; p < 4; ++p) {
      for (int m = 0; m < s.M; ++m) {
        probe[m] = p == 0   ? s.rest[m]
                   : p == 1 ? s.lo[m]
                   : p == 2 ? s.hi[m]
                            : 0.5f * (s.lo[m] + s.hi[m]);
      }
      s.Evaluate(probe, true);
      for (int k = 0; k < s.L; ++k) {
        for (int m = 0; m < s.M; ++m) {
          for (int a = 0; a < 3; ++a) {
            if (s.jac[(3 * k + a) * s.M + m] != 0.0f) used[static_cast<size_t>(k) * s.M + m] = 1;
          }
        }
      }
    }
    int count = 0;
    for (int k = 0; k < s.L; ++k) {
      s.nz_start[k] = count;
      for (int m = 0; m < s.M; ++m) {
        if (used[static_cast<size_t>(k) * s.M + m]) s.nz_muscles[count++] = m;
      }
    }
    s.nz_start[s.L] = count;
  }
  // How non-linear the model is in each muscle by itself: moving it from rest to its far
  // bound turns its own Jacobian column (a rotation kind's tangent turns with the angle;
  // a linear kind's column stays). A linear kind's coupling with a rotation kind (which
  // turns its displacement) is of the order of the rotation's step, covered by it.
  {
    const int rows = 3 * s.L;
    s.Evaluate(s.rest, true);
    float scale = 0.0f;
    for (int i = 0; i < rows * s.M; ++i) scale = std::max(scale, std::fabs(s.jac[i]));
    float column[kMaxLandmarks * 3];  // muscle m's column at rest (no heap at Init for it)
    float probe[kMaxMuscles];
    for (int m = 0; m < s.M; ++m) {
      s.Evaluate(s.rest, true);
      for (int r = 0; r < rows; ++r) column[r] = s.jac[r * s.M + m];
      for (int q = 0; q < s.M; ++q) probe[q] = s.rest[q];
      probe[m] = s.hi[m] - s.rest[m] >= s.rest[m] - s.lo[m] ? s.hi[m] : s.lo[m];
      s.Evaluate(probe, true);
      float diff = 0.0f, size = 0.0f;
      for (int r = 0; r < rows; ++r) {
        diff = std::max(diff, std::fabs(s.jac[r * s.M + m] - column[r]));
        size = std::max(size, std::fabs(column[r]));
      }
      // Rounding-level differences are no curvature; a column that is 0 at rest but not at
      // the bound counts as fully non-linear.
      s.curvature[m] = diff <= 1e-5f * scale ? 0.0f : diff / std::max(size, diff);
    }
  }
  // Eq. (4): each muscle's feature point is the mapped point it moves most (in the image
  // plane of a frontal view), at rest.
  s.Evaluate(s.rest, true);
  for (int m = 0; m < s.M; ++m) {
    s.eq4_point[m] = -1;
    float best = 1e-12f;
    for (int k = 0; k < s.L; ++k) {
      if (model.landmark_index[k] < 0) continue;
      const float dx = s.jac[(3 * k) * s.M + m], dy = s.jac[(3 * k + 1) * s.M + m];
      const float n2 = dx * dx + dy * dy;
      if (n2 > best) {
        best = n2;
        s.eq4_point[m] = k;
        s.eq4_dir[2 * m] = dx;
        s.eq4_dir[2 * m + 1] = dy;
      }
    }
  }
  impl_ = std::move(impl);
  return Status::Ok();
}

}  // namespace myoface
