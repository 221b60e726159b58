// One frame's fit: the landmarks gathered, pose and contractions by Gauss-Newton on the
// normal equations (bounded QP per step, the sparsity prior, the identity modes), and the
// paper's eq. (4) baseline.
#include "contraction_solver_impl.h"

namespace myoface {

PoseFitInput ContractionSolver::Impl::PoseInput(const float* weights) const {
  PoseFitInput in;
  in.n = n_used;
  in.point = used_point;
  in.xyz = xyz;
  in.u = u;
  in.v = v;
  in.w = weights;
  return in;
}

void ContractionSolver::Impl::Evaluate(const float* c_output_units, bool with_jacobian) {
  for (int m = 0; m < M; ++m) c_eval[m] = c_output_units[m] / gain[m];
  model.evaluate(model.evaluate_ctx, c_eval, xyz, with_jacobian ? jac : nullptr);
  if (calibration.has_neutral) {
    for (int i = 0; i < 3 * L; ++i) xyz[i] += calibration.neutral_offset[i];
  } else if (auto_active) {
    const float* est = auto_neutral.estimate();
    for (int i = 0; i < 3 * L; ++i) xyz[i] += est[i];
  } else if (IdentityInUse()) {
    for (int k = 0; k < L; ++k) {
      for (int q = identity_basis.start[k]; q < identity_basis.start[k + 1]; ++q) {
        const int j = identity_basis.modes[q];
        const float* d = identity_basis.basis + (j * L + k) * 3;
        for (int a = 0; a < 3; ++a) xyz[3 * k + a] += identity[j] * d[a];
      }
    }
  }
}

InvalidReason ContractionSolver::Impl::Gather(const Landmarks& lm) {
  n_used = 0;
  if (!lm.success) return InvalidReason::kNoFace;
  if (lm.count != config.landmark_count) return InvalidReason::kCountMismatch;
  for (int k = 0; k < L; ++k) {
    const int li = model.landmark_index[k];
    if (li < 0) continue;
    const float conf = lm.confidence[li];
    const float x = lm.x_px[li], y = lm.y_px[li];
    if (!Finite(conf)) return InvalidReason::kNonFiniteLandmarks;
    if (conf <= 0.0f) continue;  // a missing point (NaN coordinates allowed here)
    if (!Finite(x) || !Finite(y)) return InvalidReason::kNonFiniteLandmarks;
    used_point[n_used] = k;
    u[n_used] = x;
    v[n_used] = y;
    w_fit[n_used] = std::min(conf, 1.0f);
    w_pose[n_used] = w_fit[n_used] * rigid_weight[k];
    ++n_used;
  }
  if (n_used < config.min_valid_landmarks) return InvalidReason::kTooFewLandmarks;
  // Spread: bounding box and the minor axis of the point cloud.
  float xmin = u[0], xmax = u[0], ymin = v[0], ymax = v[0];
  double mx = 0, my = 0;
  for (int i = 0; i < n_used; ++i) {
    xmin = std::min(xmin, u[i]);
    xmax = std::max(xmax, u[i]);
    ymin = std::min(ymin, v[i]);
    ymax = std::max(ymax, v[i]);
    mx += u[i];
    my += v[i];
  }
  mx /= n_used;
  my /= n_used;
  double sxx = 0, syy = 0, sxy = 0;
  for (int i = 0; i < n_used; ++i) {
    const double dx = u[i] - mx, dy = v[i] - my;
    sxx += dx * dx;
    syy += dy * dy;
    sxy += dx * dy;
  }
  sxx /= n_used;
  syy /= n_used;
  sxy /= n_used;
  const double tr = 0.5 * (sxx + syy);
  const double minor_var =
      tr - std::sqrt(std::max(0.0, 0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy));
  const float size = config.min_face_size_px;
  if (std::min(xmax - xmin, ymax - ymin) < size ||
      !(std::sqrt(std::max(0.0, minor_var)) >= 0.25 * size)) {
    return InvalidReason::kDegenerateLandmarks;
  }
  // The pose fit needs some weight on the rigid points.
  float wp = 0.0f;
  for (int i = 0; i < n_used; ++i) wp += w_pose[i];
  if (!(wp > 0.0f)) {
    for (int i = 0; i < n_used; ++i) w_pose[i] = w_fit[i];
  }
  return InvalidReason::kNone;
}

InvalidReason ContractionSolver::Impl::SolveLeastSquares(bool use_prev, bool refine) {
  stats = SolverStats();
  // The prior's rates: the plain ones on a cold start, the expression-informed ones of
  // the last reading when refining this frame or warm-started from the previous one.
  const bool scaled = informed && read_scale_valid && (refine || use_prev);
  for (int side_index = 0; side_index < 2; ++side_index) {
    for (int m = 0; m < M; ++m)
      rate_scale[side_index][m] = scaled ? read_scale[side_index][m] : 1.0f;
  }
  const bool joint = config.joint_pose;
  if (!refine) {
    for (int m = 0; m < M; ++m) c_out[m] = use_prev ? prev_c[m] : rest[m];
    if (use_prev) pose = prev_pose;
    solve_identity = IdentityInUse() && joint && !use_prev && !skip_identity;
    for (int j = 0; j < K; ++j) identity[j] = use_prev && IdentityInUse() ? prev_identity[j] : 0.0f;
  } else {
    solve_identity = false;  // held at the plain solve's answer
  }
  Evaluate(c_out, true);
  if (!refine) {
    if (!use_prev && !solver_detail::FitAffinePose(PoseInput(w_pose), &pose)) {
      return InvalidReason::kDegenerateLandmarks;
    }
    // Rigid-weighted pose start. From the previous frame's pose one step suffices: the
    // joint iterations below refine the pose anyway.
    solver_detail::RefinePose(PoseInput(w_pose), use_prev ? 1 : config.pose_iterations, &pose);
  }
  const float mu = use_prev ? config.mu : 0.0f;
  const int id0 = M + solver_detail::kPoseUnknowns;  // first identity unknown
  const int nx = M + (joint ? solver_detail::kPoseUnknowns : 0) + (solve_identity ? K : 0);
  // Sparsity prior weight sparsity * noise variance: from the previous frame's fit when
  // warm-started, else none on the first (plain least-squares) iteration, whose
  // residual then gives the estimate (rss / (rows - unknowns)). Refining, the plain
  // solve's estimate, held.
  const float known_noise = refine ? noise_var : use_prev ? prev_noise_var : -1.0f;
  bool have_noise = (refine || use_prev) && known_noise >= 0.0f;
  float noise = have_noise ? known_noise : 0.0f;
  noise_var = have_noise ? known_noise : -1.0f;
  for (int j = 0; j < nx; ++j) {
    q_lo[j] = x_lo[j];
    q_hi[j] = x_hi[j];
  }
  for (int it = 0; it < config.alternations; ++it) {
    if (!(pose.s > 0.0f) || !pose.R.allFinite() || !pose.t.allFinite()) {
      return InvalidReason::kSolverFailed;
    }
    // The identity prior is weighted like the sparsity prior (MAP with the landmark
    // noise), with a floor so it holds on noise-free input too.
    // Both priors take the landmark noise, which the residual estimates on the rig's own
    // faces. Measured from the person's own neutral (calibrated or automatic), the rest of
    // a real face's residual is mostly the rig's misfit to the expression, so the
    // estimate is capped at the tracker's noise (prior_noise_cap_px, model units at this
    // scale). From the rig's neutral the person's unmodelled shape is part of the
    // residual and rightly keeps the priors strong.
    const float cap = config.prior_noise_cap_px / pose.s;
    const bool own_neutral = calibration.has_neutral || auto_active;
    const float prior_noise = own_neutral ? std::min(noise, cap * cap) : noise;
    identity_prior = std::max(prior_noise, config.identity_noise_floor);
    const float rss = BuildSystem(joint, mu);
    bool penalised = false;
    if (it > 0) {
      // The residual at the last iterate estimates the noise (for the next frame too).
      noise_var = rss / std::max(1, 2 * n_used - nx);
      if (!use_prev && !refine) noise = noise_var;
    }
    if (it > 0 || have_noise) {
      penalised = config.sparsity > 0.0f && noise > 0.0f;
      if (penalised && !have_noise) {
        for (int m = 0; m < M; ++m) side[m] = c_out[m] >= rest[m] ? 1.0f : -1.0f;
      }
      have_noise = true;
    }
    // Warm-started, the reweighting and noise come from the previous frame and stay
    // fixed, so each frame is one convex problem (Gauss-Newton converges as without the
    // prior); cold, they are refreshed from each iterate.
    const float prior_weight =
        penalised ? config.sparsity * (own_neutral ? std::min(noise, cap * cap) : noise) : 0.0f;
    const float* c_ref = use_prev ? prev_c : c_out;
    AddSparsity(prior_weight, c_ref);
    c.resize(nx);
    for (int m = 0; m < M; ++m) c[m] = c_out[m];
    for (int j = M; j < nx; ++j) c[j] = 0.0f;
    if (solve_identity) {
      for (int j = 0; j < K; ++j) c[id0 + j] = identity[j];
    }
    stats.iterations = it + 1;
    // A two-sided muscle held at rest by the prior crosses to its other side if the data
    // pull that way harder than the prior's slope there. The crossing is a property of
    // this linearised problem, so it is solved again at once with the side flipped
    // (warm-started from its answer) rather than in another Gauss-Newton iteration.
    bool crossed = false;
    for (int pass = 0; pass < kSidePasses; ++pass) {
      const BoxQp::Result qr = qp.Solve(H, g, q_lo, q_hi, &c, config.qp_max_iterations);
      stats.qp_iterations += qr.iterations;
      stats.converged = stats.converged && qr.converged;
      stats.qp_unconverged += qr.converged ? 0 : 1;
      crossed = false;
      if (!penalised) break;
      for (int m = 0; m < M; ++m) {
        if (l1_sign[m] != 0.0f || c[m] != rest[m]) continue;
        const float grad = H.row(m).head(nx).dot(c.head(nx)) - (g[m] + l1_term[m]);
        const float slope = std::fabs(l1_term[m]);
        if ((side[m] > 0.0f && grad > slope) || (side[m] < 0.0f && grad < -slope)) {
          side[m] = -side[m];
          crossed = true;
        }
      }
      if (!crossed) break;
      for (int m = 0; m < M; ++m) g[m] += l1_term[m];  // back to the data term
      AddSparsity(prior_weight, c_ref);
    }
    float change = 0.0f;          // largest contraction change as a fraction of its range
    float nonlinear_step = 0.0f;  // largest curvature * change: the step's own error
    for (int m = 0; m < M; ++m) {
      const float d = std::fabs(c[m] - c_out[m]) / range[m];
      change = std::max(change, d);
      nonlinear_step = std::max(nonlinear_step, curvature[m] * d);
      c_out[m] = c[m];
    }
    if (solve_identity) {
      for (int j = 0; j < K; ++j) {
        change = std::max(change, std::fabs(c[id0 + j] - identity[j]) / identity_basis.sd[j]);
        identity[j] = c[id0 + j];
      }
    }
    if (joint) {
      // Pose increment: rotation w (left), relative scale, shift in model units.
      const Eigen::Vector3f w(c[M], c[M + 1], c[M + 2]);
      const float angle = w.norm();
      if (angle > 0.0f) pose.R = Eigen::AngleAxisf(angle, w / angle).toRotationMatrix() * pose.R;
      pose.t += pose.s * Eigen::Vector2f(c[M + 4], c[M + 5]);
      pose.s *= 1.0f + c[M + 3];
      Eigen::Quaternionf q(pose.R);
      pose.R = q.normalized().toRotationMatrix();
    }
    // Converged (Gauss-Newton step below tolerance): the remaining iterations would not
    // move the answer, so stop early (the usual case when warm-started from a frame).
    float pose_step = 0.0f, rotation_step = 0.0f;
    if (joint) {
      rotation_step =
          std::max(Eigen::Vector3f(c[M], c[M + 1], c[M + 2]).norm(), std::fabs(c[M + 3]));
      pose_step =
          std::max(Eigen::Vector3f(c[M], c[M + 1], c[M + 2]).norm(),
                   std::max(std::fabs(c[M + 3]), std::fabs(c[M + 4]) + std::fabs(c[M + 5])));
    }
    const bool converged = change < config.convergence_tol && pose_step < config.convergence_tol &&
                           !crossed && (have_noise || config.sparsity == 0.0f);
    // Warm-started, the frame's problem is the previous one moved a little (its prior
    // weights fixed: one convex problem). The image points are linear in the shift and
    // in the linear-kind contractions; the head rotation and scale (which multiply
    // everything) and the rotation kinds such as the jaw are not, and a Gauss-Newton
    // step leaves an error of about (step x curvature) times the step. When that is
    // small, the step is taken as the answer and the next frame starts from it; one more
    // iteration would only confirm it (and cost as much again).
    const bool warm_small = joint && use_prev && !crossed && have_noise &&
                            rotation_step < config.warm_step_tol &&
                            nonlinear_step < config.warm_step_tol;
    const bool last = converged || warm_small || it + 1 == config.alternations;
    Evaluate(c_out, !last || !joint);
    if (!joint) solver_detail::RefinePose(PoseInput(w_pose), config.pose_iterations, &pose);
    if (last) break;
  }
  // The noise estimate the next frame's prior uses: the weighted residual at the answer.
  if (stats.iterations > 0) noise_var = WeightedRss() / std::max(1, 2 * n_used - nx);
  return InvalidReason::kNone;
}

float ContractionSolver::Impl::WeightedRss() const {
  float rss = 0.0f;
  const float inv_s = 1.0f / pose.s;
  for (int i = 0; i < n_used; ++i) {
    const float* X = xyz + 3 * used_point[i];
    const Eigen::Vector3f Y = pose.R * Eigen::Vector3f(X[0], X[1], X[2]);
    const float du = (u[i] - pose.t.x()) * inv_s - Y.x(), dv = (v[i] - pose.t.y()) * inv_s - Y.y();
    rss += w_fit[i] * (du * du + dv * dv);
  }
  return rss;
}

float ContractionSolver::Impl::BuildSystem(bool joint, float mu) {
  float rss = 0.0f;
  const int id0 = M + solver_detail::kPoseUnknowns;
  const int nid = solve_identity ? K : 0;
  const int nx = M + (joint ? solver_detail::kPoseUnknowns : 0) + nid;
  float* hpi = hpi_buf;  // [6 * K], identity mode j at hpi + 6 j
  for (int i = 0; i < 6 * nid; ++i) hpi[i] = 0.0f;
  float qx[solver_detail::kMaxIdentityModes], qy[solver_detail::kMaxIdentityModes];
  const float inv_s = 1.0f / pose.s;
  const Eigen::Matrix3f& R = pose.R;
  H.setZero(nx, nx);
  g.setZero(nx);
  // The pose columns of a point's two rows are sw times those of PoseMoments with k = 1
  // (model units): the 6 x 6 pose block comes from the weighted moments of Y = R X, the
  // muscle-pose cross block and the pose gradient from AddPoseColumn. Only the sparse
  // muscle-muscle block scatters.
  solver_detail::PoseMoments moments;
  float gp[6] = {};
  float* hpc = hpc_buf;  // [6 * M], column m at hpc + 6 m
  if (joint) {
    for (int i = 0; i < 6 * M; ++i) hpc[i] = 0.0f;
  }
  float rx[kMaxMuscles], ry[kMaxMuscles];
  float* Hd = H.data();
  for (int i = 0; i < n_used; ++i) {
    const int k = used_point[i];
    const float w = w_fit[i];
    const float sw = std::sqrt(w);
    const float* X = xyz + 3 * k;
    const float* J0 = jac + (3 * k + 0) * M;
    const float* J1 = jac + (3 * k + 1) * M;
    const float* J2 = jac + (3 * k + 2) * M;
    const int* nz = nz_muscles + nz_start[k];
    const int n = nz_start[k + 1] - nz_start[k];
    float ax = 0.0f, ay = 0.0f;  // a_c . c_cur
    for (int j = 0; j < n; ++j) {
      const int m = nz[j];
      const float sc = sw / gain[m];
      rx[j] = (R(0, 0) * J0[m] + R(0, 1) * J1[m] + R(0, 2) * J2[m]) * sc;
      ry[j] = (R(1, 0) * J0[m] + R(1, 1) * J1[m] + R(1, 2) * J2[m]) * sc;
      ax += rx[j] * c_out[m];
      ay += ry[j] * c_out[m];
    }
    // Identity rows: the modes that move this point (linear, like the linear kinds).
    const int* idm = identity_basis.modes + identity_basis.start[k];
    const int ni = nid > 0 ? identity_basis.start[k + 1] - identity_basis.start[k] : 0;
    for (int j = 0; j < ni; ++j) {
      const float* d = identity_basis.basis + (idm[j] * L + k) * 3;
      qx[j] = (R(0, 0) * d[0] + R(0, 1) * d[1] + R(0, 2) * d[2]) * sw;
      qy[j] = (R(1, 0) * d[0] + R(1, 1) * d[1] + R(1, 2) * d[2]) * sw;
      ax += qx[j] * identity[idm[j]];
      ay += qy[j] * identity[idm[j]];
    }
    const Eigen::Vector3f Y = R * Eigen::Vector3f(X[0], X[1], X[2]);
    const float bx = sw * ((u[i] - pose.t.x()) * inv_s - Y.x()) + ax;
    const float by = sw * ((v[i] - pose.t.y()) * inv_s - Y.y()) + ay;
    rss += (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
    // nz is ascending, so (nz[b], nz[a]) with b <= a is in the upper triangle: column
    // nz[a] of the column-major H, rows nz[b] -- one column, no stride.
    for (int a = 0; a < n; ++a) {
      const float xa = rx[a], ya = ry[a];
      float* col = Hd + static_cast<std::ptrdiff_t>(nz[a]) * nx;
      for (int bb = 0; bb <= a; ++bb) col[nz[bb]] += xa * rx[bb] + ya * ry[bb];
      g[nz[a]] += xa * bx + ya * by;
    }
    // Identity-identity and identity-muscle blocks, both triangles (outside the blocks
    // mirrored below).
    for (int j = 0; j < ni; ++j) {
      const int r = id0 + idm[j];
      for (int jj = 0; jj < ni; ++jj) H(r, id0 + idm[jj]) += qx[j] * qx[jj] + qy[j] * qy[jj];
      for (int a = 0; a < n; ++a) {
        const float v = qx[j] * rx[a] + qy[j] * ry[a];
        H(r, nz[a]) += v;
        H(nz[a], r) += v;
      }
      g[r] += qx[j] * bx + qy[j] * by;
    }
    if (joint) {
      const float yx = Y.x(), yy = Y.y(), yz = Y.z();
      moments.Add<float>(w, yx, yy, yz);
      solver_detail::AddPoseColumn<float>(1.0f, yx, yy, yz, sw * bx, sw * by, gp);
      for (int a = 0; a < n; ++a) {
        solver_detail::AddPoseColumn<float>(1.0f, yx, yy, yz, sw * rx[a], sw * ry[a],
                                            hpc + 6 * nz[a]);
      }
      for (int j = 0; j < ni; ++j) {
        solver_detail::AddPoseColumn<float>(1.0f, yx, yy, yz, sw * qx[j], sw * qy[j],
                                            hpi + 6 * idm[j]);
      }
    }
  }
  if (joint) {
    // The 6 x 6 pose block's lower triangle (the upper one is mirrored below).
    const Eigen::Matrix<double, 6, 6> hpp = moments.Block(1.0, false);
    for (int a = 0; a < 6; ++a) {
      for (int b = 0; b <= a; ++b) H(M + a, M + b) = static_cast<float>(hpp(a, b));
      g[M + a] = gp[a];
      for (int m = 0; m < M; ++m) H(M + a, m) = hpc[6 * m + a];
    }
  }
  for (int m = 0; m < M; ++m) {
    const float inv_r2 = 1.0f / (range[m] * range[m]);
    H(m, m) += (config.lambda + mu) * inv_r2;
    if (mu > 0.0f) g[m] += mu * inv_r2 * prev_c[m];
  }
  for (int j = 0; j < nid; ++j) {
    const float sd = identity_basis.sd[j];
    H(id0 + j, id0 + j) += identity_prior / (sd * sd);
    for (int a = 0; a < 6; ++a) {
      H(M + a, id0 + j) = hpi[6 * j + a];
      H(id0 + j, M + a) = hpi[6 * j + a];
    }
  }
  // A whisper of damping on the pose increment keeps H definite with few points.
  for (int j = M; j < M + solver_detail::kPoseUnknowns && j < nx; ++j)
    H(j, j) += 1e-6f * (1.0f + H(j, j));
  // Symmetric fill: the muscle block was accumulated in its upper triangle, the pose
  // rows (cross block and 6 x 6 block) in the lower one.
  auto hcc = H.topLeftCorner(M, M);
  hcc.triangularView<Eigen::StrictlyLower>() = hcc.transpose();
  if (joint) {
    H.block(0, M, M, 6) = H.block(M, 0, 6, M).transpose();
    auto hpp = H.block(M, M, 6, 6);
    hpp.triangularView<Eigen::StrictlyUpper>() = hpp.transpose();
  }
  return rss;
}

void ContractionSolver::Impl::AddSparsity(float weight, const float* c_ref) {
  const int nx = static_cast<int>(g.size());
  for (int j = 0; j < nx; ++j) {
    q_lo[j] = x_lo[j];
    q_hi[j] = x_hi[j];
  }
  const float eps = config.reweight_eps;
  for (int m = 0; m < M; ++m) {
    l1_term[m] = 0.0f;
    if (!(weight > 0.0f)) continue;
    float sign = l1_sign[m];
    if (sign == 0.0f) {
      // Two-sided range: the prior is |c - rest|; this iteration works on one side.
      if (side[m] == 0.0f) side[m] = c_ref[m] >= rest[m] ? 1.0f : -1.0f;
      sign = side[m];
      if (sign > 0.0f)
        q_lo[m] = rest[m];
      else
        q_hi[m] = rest[m];
    }
    float wm = weight * rate_scale[sign > 0.0f ? 0 : 1][m];
    if (eps > 0.0f) wm /= 1.0f + std::fabs(c_ref[m] - rest[m]) / (range[m] * eps);
    l1_term[m] = wm * sign / range[m];
    g[m] -= l1_term[m];
  }
}

InvalidReason ContractionSolver::Impl::SolveEq4() {
  for (int m = 0; m < M; ++m) c_out[m] = 0.0f;
  Evaluate(c_out, false);  // the (person's) neutral
  float s = 0.0f, theta = 0.0f;
  Eigen::Vector2f t;
  // The size/position normalisation uses the rigid points only (rigid weight >= 0.5),
  // so the expression being measured does not shift it; all points if too few.
  int rigid = 0;
  for (int i = 0; i < n_used; ++i) {
    w_eq4[i] = rigid_weight[used_point[i]] >= 0.5f ? w_fit[i] : 0.0f;
    rigid += w_eq4[i] > 0.0f;
  }
  if (rigid < 3) {
    for (int i = 0; i < n_used; ++i) w_eq4[i] = w_fit[i];
  }
  if (!solver_detail::FitSimilarity2d(PoseInput(w_eq4), &s, &theta, &t)) {
    return InvalidReason::kDegenerateLandmarks;
  }
  const Eigen::Rotation2Df inv_rot(-theta);
  int slot_of_point[kMaxLandmarks];
  for (int k = 0; k < L; ++k) slot_of_point[k] = -1;
  for (int i = 0; i < n_used; ++i) slot_of_point[used_point[i]] = i;
  for (int m = 0; m < M; ++m) {
    const int k = eq4_point[m];
    const int i = k >= 0 ? slot_of_point[k] : -1;
    if (i < 0) continue;
    const Eigen::Vector2f q = inv_rot * (Eigen::Vector2f(u[i], v[i]) - t) / s;  // (x, -y)
    const float dx = q.x() - xyz[3 * k], dy = -q.y() - xyz[3 * k + 1];
    const float* d = eq4_dir + 2 * m;
    const float raw = (dx * d[0] + dy * d[1]) / (d[0] * d[0] + d[1] * d[1]);
    c_out[m] = raw * gain[m];
  }
  const float ct = std::cos(theta), st = std::sin(theta);
  pose.R << ct, st, 0.0f, st, -ct, 0.0f, 0.0f, 0.0f, -1.0f;
  pose.s = s;
  pose.t = t;
  Evaluate(c_out, false);
  return InvalidReason::kNone;
}

float ContractionSolver::Impl::Residual() const {
  double sum = 0.0;
  for (int i = 0; i < n_used; ++i) {
    const float* X = xyz + 3 * used_point[i];
    const Eigen::Vector3f Y = pose.R * Eigen::Vector3f(X[0], X[1], X[2]);
    const double du = pose.s * Y.x() + pose.t.x() - u[i];
    const double dv = pose.s * Y.y() + pose.t.y() - v[i];
    sum += du * du + dv * dv;
  }
  return n_used > 0 ? static_cast<float>(std::sqrt(sum / n_used)) : 0.0f;
}

InvalidReason ContractionSolver::Impl::SolveFrame(const Landmarks& lm, bool use_prev) {
  const InvalidReason reason = Gather(lm);
  if (reason != InvalidReason::kNone) return reason;
  InvalidReason r =
      config.method == SolverMethod::kPaperEq4 ? SolveEq4() : SolveChoosingIdentity(use_prev);
  if (r == InvalidReason::kNone && use_prev && config.method != SolverMethod::kPaperEq4 &&
      Jumped()) {
    const SolverStats warm = stats;
    r = SolveChoosingIdentity(false);
    stats.iterations += warm.iterations;
    stats.qp_iterations += warm.qp_iterations;
    stats.converged = stats.converged && warm.converged;
    stats.qp_unconverged += warm.qp_unconverged;
    stats.cold_resolve = true;
  }
  if (r != InvalidReason::kNone) return r;
  residual_px = Residual();
  bool finite = Finite(residual_px) && Finite(pose.s) && pose.R.allFinite() && pose.t.allFinite();
  for (int m = 0; m < M; ++m) finite = finite && Finite(c_out[m]);
  return finite ? InvalidReason::kNone : InvalidReason::kSolverFailed;
}

InvalidReason ContractionSolver::Impl::RefineWithExpressionPrior() {
  const SolverStats plain = stats;
  // The answer so far, kept in case the refined solve fails.
  const WeakPose pose_plain = pose;
  const float noise_plain = noise_var;
  for (int m = 0; m < M; ++m) saved_c[m] = c_out[m];
  InvalidReason r = SolveLeastSquares(false, true);
  stats.iterations += plain.iterations;
  stats.qp_iterations += plain.qp_iterations;
  stats.converged = stats.converged && plain.converged;
  stats.qp_unconverged += plain.qp_unconverged;
  stats.cold_resolve = plain.cold_resolve;
  stats.informed_resolve = true;
  bool finite = r == InvalidReason::kNone && Finite(pose.s) && pose.R.allFinite();
  for (int m = 0; m < M; ++m) finite = finite && Finite(c_out[m]);
  if (finite) return InvalidReason::kNone;
  pose = pose_plain;
  noise_var = noise_plain;
  for (int m = 0; m < M; ++m) c_out[m] = saved_c[m];
  Evaluate(c_out, false);
  stats.informed_resolve = false;
  return InvalidReason::kNone;
}

InvalidReason ContractionSolver::Impl::SolveChoosingIdentity(bool use_prev) {
  InvalidReason r = SolveLeastSquares(use_prev);
  if (r != InvalidReason::kNone || !solve_identity || !(config.identity_test > 0.0f)) return r;
  const int dof = std::max(1, 2 * n_used - (M + solver_detail::kPoseUnknowns + K));
  const float rss_with = WeightedRss();
  const float noise_with = std::max(rss_with / dof, config.identity_noise_floor);
  // Keep the answer with the modes, to restore it.
  const SolverStats stats_with = stats;
  const WeakPose pose_with = pose;
  const float noise_var_with = noise_var;
  for (int m = 0; m < M; ++m) saved_c[m] = c_out[m];
  for (int j = 0; j < K; ++j) saved_identity[j] = identity[j];
  skip_identity = true;
  r = SolveLeastSquares(false);
  skip_identity = false;
  stats.iterations += stats_with.iterations;
  stats.qp_iterations += stats_with.qp_iterations;
  stats.converged = stats.converged && stats_with.converged;
  stats.qp_unconverged += stats_with.qp_unconverged;
  const float f = (WeightedRss() - rss_with) / (static_cast<float>(K) * noise_with);
  if (r == InvalidReason::kNone && f < config.identity_test) {
    solve_identity = false;
    return r;
  }
  // The modes explain the face: back to their answer.
  pose = pose_with;
  noise_var = noise_var_with;
  for (int m = 0; m < M; ++m) c_out[m] = saved_c[m];
  for (int j = 0; j < K; ++j) identity[j] = saved_identity[j];
  solve_identity = true;
  Evaluate(c_out, false);
  return InvalidReason::kNone;
}

}  // namespace myoface
