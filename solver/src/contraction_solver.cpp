#include "myoface/solver/contraction_solver.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "box_qp.h"
#include "eigen_types.h"
#include "auto_neutral.h"
#include "expression_fit.h"
#include "identity_basis.h"
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/eye_estimator.h"
#include "myoface/solver/one_euro_filter.h"
#include "weak_perspective_pose.h"
#include "myoface/core/math_constants.h"

namespace myoface {

using solver_detail::BoxQp;
using solver_detail::ExpressionFit;
using solver_detail::MatM;
using solver_detail::PoseFitInput;
using solver_detail::VecM;
using solver_detail::WeakPose;

const char* SolverMethodName(SolverMethod method) {
  switch (method) {
    case SolverMethod::kBoundedLeastSquares: return "lsq";
    case SolverMethod::kPaperEq4: return "eq4";
  }
  return "unknown";
}

namespace {

// Model axes: x to the subject's left (image right when frontal), y up, z out of the face
// towards the camera. Camera axes: x right, y down, z forward. A frontal face therefore
// has R(model->camera) = diag(1, -1, -1); head yaw/pitch/roll are measured from it.
const Eigen::Matrix3f kFrontal = Eigen::Vector3f(1.0f, -1.0f, -1.0f).asDiagonal();


void PoseToHeadPose(const WeakPose& pose, HeadPose* out) {
  Eigen::Quaternionf q(pose.R);
  q.normalize();
  out->quat_wxyz[0] = q.w();
  out->quat_wxyz[1] = q.x();
  out->quat_wxyz[2] = q.y();
  out->quat_wxyz[3] = q.z();
  // R = F * Ry(yaw) * Rx(pitch) * Rz(roll)  (F = kFrontal, model axes).
  const Eigen::Matrix3f h = kFrontal * pose.R;
  const float sp = std::max(-1.0f, std::min(1.0f, -h(1, 2)));
  out->pitch_deg = std::asin(sp) * kRadToDegF;
  out->yaw_deg = std::atan2(h(0, 2), h(2, 2)) * kRadToDegF;
  out->roll_deg = std::atan2(h(1, 0), h(1, 1)) * kRadToDegF;
  out->tx_px = pose.t.x();
  out->ty_px = pose.t.y();
  out->scale = pose.s;
}

bool Finite(float v) { return std::isfinite(v); }

}  // namespace

struct ContractionSolver::Impl {
  SolverModel model;
  SolverConfig config;
  int L = 0, M = 0;

  // Per-muscle constants.
  float lo[kMaxMuscles] = {}, hi[kMaxMuscles] = {}, range[kMaxMuscles] = {},
        rest[kMaxMuscles] = {};
  // Bounds of the QP unknowns: the muscle ranges, then +-inf for the pose increment.
  float x_lo[solver_detail::kMaxUnknowns] = {}, x_hi[solver_detail::kMaxUnknowns] = {};
  float rigid_weight[kMaxLandmarks] = {};
  // Sign of the sparsity prior's term (c - rest) / range: +1 for ranges [rest = lo, hi],
  // -1 for [lo, hi = rest], 0 for two-sided ranges (the sign is then `side`, below).
  float l1_sign[kMaxMuscles] = {};
  // Landmark noise variance per coordinate (model units^2) estimated from the fit residual.
  float noise_var = -1.0f, prev_noise_var = -1.0f;
  // Per iteration: the QP's bounds, the prior's linear term, and the side a two-sided
  // muscle is on (+1: [rest, hi], -1: [lo, rest]).
  float q_lo[solver_detail::kMaxUnknowns] = {}, q_hi[solver_detail::kMaxUnknowns] = {};
  float l1_term[kMaxMuscles] = {};
  float side[kMaxMuscles] = {};

  // Calibration.
  PersonCalibration calibration;
  float gain[kMaxMuscles] = {};

  // Frame inputs, over the n_used valid feature points.
  int n_used = 0;
  int used_point[kMaxLandmarks] = {};
  float u[kMaxLandmarks] = {}, v[kMaxLandmarks] = {};
  float w_fit[kMaxLandmarks] = {};   // confidence: weight in the contraction step
  float w_pose[kMaxLandmarks] = {};  // confidence * rigid weight: weight in the pose step
  float w_eq4[kMaxLandmarks] = {};   // eq. (4) normalisation: rigid points only

  // Model evaluation.
  float c_eval[kMaxMuscles] = {};
  float xyz[kMaxLandmarks * 3] = {};
  float jac[kMaxLandmarks * 3 * kMaxMuscles] = {};

  // Contraction step.
  float hpc_buf[6 * kMaxMuscles] = {};  // BuildSystem's muscle-pose cross block
  MatM H;
  VecM g, c;
  BoxQp qp;

  // Sparsity of the Jacobian: the muscles that move point k are
  // nz_muscles[nz_start[k] .. nz_start[k+1]), ascending (probed at Init).
  int nz_start[kMaxLandmarks + 1] = {};
  int nz_muscles[kMaxLandmarks * kMaxMuscles] = {};

  // How far each muscle's own Jacobian column turns over its range, relative to its size:
  // 0 for the linear kinds, ~ the angle range (radians) for a rotation kind (probed at
  // Init). A step of d (fraction of the range) is then linear to within ~ curvature * d.
  float curvature[kMaxMuscles] = {};

  // Eq. (4) baseline: the feature point and its per-unit xy displacement per muscle.
  int eq4_point[kMaxMuscles] = {};
  float eq4_dir[kMaxMuscles * 2] = {};

  ExpressionFit expressions;
  EyeEstimator eyes;  // openness and gaze per eye, after the pose (eye_estimator.h)

  // Identity modes (face shape) and their coefficients: solved on a cold frame with the
  // rig's neutral, held on the warm-started frames that follow; unused with a calibrated
  // neutral (which carries the person's shape itself).
  solver_detail::IdentityBasis identity_basis;
  int K = 0;
  bool solve_identity = false;  // this frame's system includes the identity unknowns
  bool skip_identity = false;   // SolveLeastSquares leaves the identity modes at 0
  float identity[solver_detail::kMaxIdentityModes] = {};
  float prev_identity[solver_detail::kMaxIdentityModes] = {};
  float saved_identity[solver_detail::kMaxIdentityModes] = {};  // SolveChoosingIdentity
  float saved_c[kMaxMuscles] = {};
  float identity_prior = 0.0f;  // noise variance the identity prior is weighted with
  float hpi_buf[6 * solver_detail::kMaxIdentityModes] = {};  // pose-identity cross block

  // Expression reading (expression_reading.h): the feature points whose displacement it
  // reads (iBUG 17..67: brows, eyes, nose and mouth; the jaw line moves with the head more
  // than with the face), reading_slot[k] = the point's slot or -1; reading_ok when the rig
  // has all of them; reading_active when the compiled-in tables were fitted for this rig
  // (class_expression: the rig expression of each class). `displacement` is this frame's,
  // `held_displacement` the last valid one's.
  bool reading_ok = false, reading_active = false;
  float hold_scratch[kReadingFeatures] = {};
  float score[kReadingClasses] = {};  // this frame's reading scores (smoothed on video)
  int reading_slot[kMaxLandmarks] = {};
  int class_expression[kReadingClasses] = {};
  float displacement[kReadingFeatures] = {};
  float held_displacement[kReadingFeatures] = {};
  OneEuroFilter filter_score[kReadingClasses];

  // The automatic neutral (video): in use once settled, unless a calibration is set.
  solver_detail::AutoNeutral auto_neutral;
  bool auto_active = false;
  float auto_sample[kMaxLandmarks * 3] = {};

  bool IdentityInUse() const {
    return K > 0 && config.identity && !calibration.has_neutral && !auto_active;
  }

  // The used landmark i back in model space at the solved pose, as an offset from the
  // rig's neutral point: in model axes within the image plane (depth is not observed).
  Eigen::Vector3f BackProjectedOffset(int i) const {
    const int k = used_point[i];
    const float inv_s = 1.0f / pose.s;
    const float ru = (u[i] - pose.t.x()) * inv_s, rv = (v[i] - pose.t.y()) * inv_s;
    const Eigen::Vector3f X0(model.neutral_xyz[3 * k], model.neutral_xyz[3 * k + 1],
                             model.neutral_xyz[3 * k + 2]);
    const Eigen::Vector3f Y = pose.R * X0;
    return pose.R.row(0).transpose() * (ru - Y.x()) + pose.R.row(1).transpose() * (rv - Y.y());
  }

  // Offset of feature point k's person neutral from the rig's neutral (model units): the
  // calibrated or automatic neutral, else none. Not the identity modes' shape: their split
  // of a stranger's displacement into shape and expression is the priors' guess (a raised
  // brow is partly "brows sit higher"), while the reading, fitted on many people, has
  // learnt from its within-class spread which directions are a person's shape; read from
  // the rig's neutral it does better (docs/solver.md, "Real faces").
  Eigen::Vector3f NeutralOffset(int k) const {
    Eigen::Vector3f o = Eigen::Vector3f::Zero();
    if (calibration.has_neutral) {
      for (int a = 0; a < 3; ++a) o[a] = calibration.neutral_offset[3 * k + a];
    } else if (auto_active) {
      for (int a = 0; a < 3; ++a) o[a] = auto_neutral.estimate()[3 * k + a];
    }
    return o;
  }

  // The expression reading's landmark features of this frame: each reading point's
  // displacement from the person's neutral (or the rig's), model x and y (a missing point
  // reads 0).
  void ComputeDisplacementFeatures() {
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

  // Offers this frame's shape (landmarks back into model space at the solved pose, minus
  // the rig's neutral) and expressiveness to the automatic neutral.
  void OfferAutoNeutral(double time_s) {
    const float* est = auto_neutral.estimate();
    for (int i = 0; i < 3 * L; ++i) auto_sample[i] = auto_active ? est[i] : 0.0f;
    for (int i = 0; i < n_used; ++i) {
      const Eigen::Vector3f o = BackProjectedOffset(i);
      for (int a = 0; a < 3; ++a) auto_sample[3 * used_point[i] + a] = o[a];
    }
    float expressive = 0.0f;
    for (int m = 0; m < M; ++m) expressive += std::fabs(c_out[m] - rest[m]) / range[m];
    if (auto_neutral.Offer(time_s, auto_sample, expressive) && auto_neutral.ready()) auto_active = true;
  }


  SolverStats stats;
  // Result of the last SolveFrame.
  float c_out[kMaxMuscles] = {};
  WeakPose pose;
  float residual_px = 0.0f;

  // Temporal state.
  bool has_prev = false;   // prev_c / prev_pose are from a recent valid frame
  float prev_c[kMaxMuscles] = {};
  WeakPose prev_pose;
  bool has_last_valid = false;
  double last_valid_time = 0.0;
  double last_time = 0.0;
  bool has_last_time = false;
  FaceState last_valid;
  OneEuroFilter filter_c[kMaxMuscles];
  OneEuroFilter filter_q[4], filter_t[2], filter_s;
  bool filters_primed = false;
  float last_q[4] = {1, 0, 0, 0};

  PoseFitInput PoseInput(const float* weights) const {
    PoseFitInput in;
    in.n = n_used;
    in.point = used_point;
    in.xyz = xyz;
    in.u = u;
    in.v = v;
    in.w = weights;
    return in;
  }

  void ResetNeutral() {
    auto_neutral.Reset();
    auto_active = false;
  }

  void ResetTemporal() {
    has_prev = false;
    has_last_valid = false;
    has_last_time = false;
    filters_primed = false;
    for (int m = 0; m < M; ++m) filter_c[m].Reset();
    for (auto& f : filter_q) f.Reset();
    for (auto& f : filter_t) f.Reset();
    for (auto& f : filter_score) f.Reset();
    filter_s.Reset();
  }

  void ConfigureFilters() {
    const SmoothingConfig& s = config.smoothing;
    for (int m = 0; m < kMaxMuscles; ++m) filter_c[m].Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
    for (auto& f : filter_q) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
    for (auto& f : filter_t) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
    for (auto& f : filter_score) f.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
    filter_s.Configure(s.min_cutoff_hz, s.beta, s.d_cutoff_hz);
  }

  // Calls the model and adds the person's neutral offsets (c_raw = c_out / gain).
  void Evaluate(const float* c_output_units, bool with_jacobian) {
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

  // Checks the frame and gathers the valid feature points.
  InvalidReason Gather(const Landmarks& lm) {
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
    const double minor_var = tr - std::sqrt(std::max(0.0, 0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy));
    const float size = config.min_face_size_px;
    if (std::min(xmax - xmin, ymax - ymin) < size || !(std::sqrt(std::max(0.0, minor_var)) >= 0.25 * size)) {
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

  // Bounded solves per Gauss-Newton iteration while two-sided muscles cross rest.
  static constexpr int kSidePasses = 3;

  // Pose + bounded least squares. A rigid-weighted pose step starts each frame; then each
  // of the fixed number of iterations re-evaluates the model at the current c (rotation
  // kinds re-linearised) and solves the bounded problem, either for the contractions and a
  // pose increment together (joint Gauss-Newton, the default) or for the contractions
  // alone followed by another pose step (plain alternation). Reads prev_* when use_prev.
  InvalidReason SolveLeastSquares(bool use_prev) {
    stats = SolverStats();
    for (int m = 0; m < M; ++m) c_out[m] = use_prev ? prev_c[m] : rest[m];
    if (use_prev) pose = prev_pose;
    const bool joint = config.joint_pose;
    solve_identity = IdentityInUse() && joint && !use_prev && !skip_identity;
    for (int j = 0; j < K; ++j) identity[j] = use_prev && IdentityInUse() ? prev_identity[j] : 0.0f;
    Evaluate(c_out, true);
    if (!use_prev && !solver_detail::FitAffinePose(PoseInput(w_pose), &pose)) {
      return InvalidReason::kDegenerateLandmarks;
    }
    // Rigid-weighted pose start. From the previous frame's pose one step suffices: the
    // joint iterations below refine the pose anyway.
    solver_detail::RefinePose(PoseInput(w_pose), use_prev ? 1 : config.pose_iterations, &pose);
    const float mu = use_prev ? config.mu : 0.0f;
    const int id0 = M + solver_detail::kPoseUnknowns;  // first identity unknown
    const int nx = M + (joint ? solver_detail::kPoseUnknowns : 0) + (solve_identity ? K : 0);
    // Sparsity prior weight sparsity * noise variance: from the previous frame's fit when
    // warm-started, else none on the first (plain least-squares) iteration, whose
    // residual then gives the estimate (rss / (rows - unknowns)).
    bool have_noise = use_prev && prev_noise_var >= 0.0f;
    float noise = have_noise ? prev_noise_var : 0.0f;
    noise_var = have_noise ? prev_noise_var : -1.0f;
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
        if (!use_prev) noise = noise_var;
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
      float change = 0.0f;            // largest contraction change as a fraction of its range
      float nonlinear_step = 0.0f;    // largest curvature * change: the step's own error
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
        rotation_step = std::max(Eigen::Vector3f(c[M], c[M + 1], c[M + 2]).norm(), std::fabs(c[M + 3]));
        pose_step = std::max(Eigen::Vector3f(c[M], c[M + 1], c[M + 2]).norm(),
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
                              rotation_step < config.warm_step_tol && nonlinear_step < config.warm_step_tol;
      const bool last = converged || warm_small || it + 1 == config.alternations;
      Evaluate(c_out, !last || !joint);
      if (!joint) solver_detail::RefinePose(PoseInput(w_pose), config.pose_iterations, &pose);
      if (last) break;
    }
    // The noise estimate the next frame's prior uses: the weighted residual at the answer.
    if (stats.iterations > 0) noise_var = WeightedRss() / std::max(1, 2 * n_used - nx);
    return InvalidReason::kNone;
  }

  // sum_i w_fit ((u_i - t) / s - (R X_i)_xy)^2 at the current pose and xyz: the data term
  // of the contraction step, in model units (as BuildSystem's rss).
  float WeightedRss() const {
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

  // The normal equations of the linearised system at (c_out, pose), residuals in model
  // units. Per used point k the two image rows are
  //   a = sqrt(w) [R2 J_k / gain | P_k],   target sqrt(w) ((u - t)/s - R2 X_k) + a_c . c_cur
  // with P_k the derivative of the projection by the pose increment (joint only). A muscle
  // moves only the points near it, so each point's rows are gathered over the muscles
  // whose Jacobian entries there are non-zero and H = sum a'a is accumulated from those
  // short rows: the cost is sum_k (nnz_k + 6)^2 instead of 2L (M + 6)^2.
  float BuildSystem(bool joint, float mu) {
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
          solver_detail::AddPoseColumn<float>(1.0f, yx, yy, yz, sw * rx[a], sw * ry[a], hpc + 6 * nz[a]);
        }
        for (int j = 0; j < ni; ++j) {
          solver_detail::AddPoseColumn<float>(1.0f, yx, yy, yz, sw * qx[j], sw * qy[j], hpi + 6 * idm[j]);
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
    for (int j = M; j < M + solver_detail::kPoseUnknowns && j < nx; ++j) H(j, j) += 1e-6f * (1.0f + H(j, j));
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

  // The sparsity prior for this iteration, linearised at c_ref (majorise-minimise for the
  // log penalty): a linear term weight / (1 + |c_ref - rest| / (range eps)) * sign * c / range,
  // which the box QP takes exactly (with a one-sided range the sign is fixed; a
  // two-sided one is solved on the side it is on). Sets the QP's bounds (q_lo, q_hi).
  void AddSparsity(float weight, const float* c_ref) {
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
        if (sign > 0.0f) q_lo[m] = rest[m]; else q_hi[m] = rest[m];
      }
      float wm = weight;
      if (eps > 0.0f) wm /= 1.0f + std::fabs(c_ref[m] - rest[m]) / (range[m] * eps);
      l1_term[m] = wm * sign / range[m];
      g[m] -= l1_term[m];
    }
  }

  // The seed paper's eq. (4) after a 2D similarity normalisation onto the neutral.
  InvalidReason SolveEq4() {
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

  float Residual() const {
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

  InvalidReason SolveFrame(const Landmarks& lm, bool use_prev) {
    const InvalidReason reason = Gather(lm);
    if (reason != InvalidReason::kNone) return reason;
    InvalidReason r = config.method == SolverMethod::kPaperEq4 ? SolveEq4() : SolveChoosingIdentity(use_prev);
    if (r == InvalidReason::kNone && use_prev && config.method != SolverMethod::kPaperEq4 && Jumped()) {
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

  // A cold frame with the identity modes is solved again without them, and the simpler
  // answer kept unless the modes explain clearly more than noise would (an F test: the
  // drop in residual per mode against the noise variance of the fit with them, the
  // variance floored at identity_noise_floor). A stranger's shape (brows millimetres
  // higher, a narrower mouth) passes by far; on a face the rig's neutral already explains
  // (the rig's own frames) the modes would only take up noise and part of the expression.
  InvalidReason SolveChoosingIdentity(bool use_prev) {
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

  // The warm-started answer (c_out, pose) against the previous frame's (SolverConfig::
  // jump_tol). Warm-started, the temporal prior pulls towards prev_c and the sparsity
  // prior is linearised there with the previous frame's noise level: right for a face that
  // moves a little, biased for one that jumped (a blink closing in two frames, a new head
  // pose), which the cold solve has no reason to be.
  bool Jumped() const {
    const float tol = config.jump_tol;
    if (!(tol > 0.0f)) return false;
    for (int m = 0; m < M; ++m) {
      if (std::fabs(c_out[m] - prev_c[m]) > tol * range[m]) return true;
    }
    const Eigen::Quaternionf turn(pose.R * prev_pose.R.transpose());
    return Eigen::AngleAxisf(turn).angle() > tol || std::fabs(pose.s - prev_pose.s) > tol * prev_pose.s;
  }

  static float Normalised(float c, float rest_value, float hi_value) {
    const float span = hi_value - rest_value;
    if (!(span > 0.0f)) return 0.0f;
    return std::max(0.0f, std::min(1.0f, (c - rest_value) / span));
  }

  void FillNeutralSource(FaceState* st) const {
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

  // The fitted reading's class scores of displacements `d`, from the table of the neutral
  // in use.
  void ScoreReading(const float* d, float* out) const {
    const ReadingNeutral which = calibration.has_neutral ? ReadingNeutral::kCalibrated
                                 : auto_active          ? ReadingNeutral::kAutomatic
                                                        : ReadingNeutral::kModel;
    ScoreExpression(DefaultExpressionReading().table[static_cast<int>(which)], d, out);
  }

  // Expression weights from the reading's class scores (the fitted reading) or from the
  // contractions (the prototype fit, on a rig the reading was not fitted for).
  void FillExpressions(const float* scores, FaceState* st) {
    st->num_expressions = model.num_expressions;
    if (!reading_active) {
      expressions.Fit(st->contraction, st->expression_weight, &st->top_expression, &st->top_confidence);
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

  // Expression weights, AUs and the eye/jaw scalars from state->contraction and the
  // reading's scores.
  void FillDerived(const float* scores, FaceState* st) {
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

  // A frame that could not be solved: the held, decaying last valid state (or neutral).
  void Hold(const Landmarks& lm, InvalidReason reason, FaceState* st) {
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
      for (int m = 0; m < M; ++m) st->contraction[m] = rest[m] + f * (last_valid.contraction[m] - rest[m]);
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

  void Smooth(float dt, bool fresh) {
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
};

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

SolverStats ContractionSolver::last_stats() const { return impl_ ? impl_->stats : SolverStats(); }

const PersonCalibration& ContractionSolver::calibration() const {
  static const PersonCalibration kNone;
  return impl_ ? impl_->calibration : kNone;
}

namespace {

Status ValidateConfig(const SolverConfig& c) {
  auto bad = [](const char* field, double value, const char* want) {
    return Status::Error(StatusCode::kInvalidArgument, "solver config: %s = %g, must be %s", field,
                         value, want);
  };
  if (c.method != SolverMethod::kBoundedLeastSquares && c.method != SolverMethod::kPaperEq4) {
    return bad("method", static_cast<int>(c.method), "lsq (0) or eq4 (1)");
  }
  if (c.landmark_count < 1 || c.landmark_count > kMaxLandmarks) return bad("landmark_count", c.landmark_count, "1..kMaxLandmarks (128)");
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
  if (!(c.sparsity >= 0.0f) || !Finite(c.sparsity)) return bad("sparsity", c.sparsity, "finite and >= 0");
  if (!(c.reweight_eps >= 0.0f) || !Finite(c.reweight_eps)) return bad("reweight_eps", c.reweight_eps, "finite and >= 0");
  if (c.alternations < 1 || c.alternations > 20) return bad("alternations", c.alternations, "1..20");
  if (c.pose_iterations < 1 || c.pose_iterations > 50) return bad("pose_iterations", c.pose_iterations, "1..50");
  if (!(c.convergence_tol >= 0.0f) || !Finite(c.convergence_tol)) return bad("convergence_tol", c.convergence_tol, "finite and >= 0");
  if (!(c.warm_step_tol >= 0.0f) || !Finite(c.warm_step_tol)) return bad("warm_step_tol", c.warm_step_tol, "finite and >= 0");
  if (!Finite(c.jump_tol)) return bad("jump_tol", c.jump_tol, "finite (<= 0: no jump check)");
  if (c.qp_max_iterations < 1 || c.qp_max_iterations > 100000) return bad("qp_max_iterations", c.qp_max_iterations, "1..100000");
  if (c.min_valid_landmarks < 4) return bad("min_valid_landmarks", c.min_valid_landmarks, ">= 4 (the pose needs 4 points)");
  if (!(c.min_face_size_px > 0.0f) || !Finite(c.min_face_size_px)) return bad("min_face_size_px", c.min_face_size_px, "> 0");
  if (!(c.hold_time_s >= 0.0f) || !Finite(c.hold_time_s)) return bad("hold_time_s", c.hold_time_s, ">= 0");
  if (!(c.decay_time_s >= 0.0f) || !Finite(c.decay_time_s)) return bad("decay_time_s", c.decay_time_s, ">= 0");
  if (!(c.default_frame_dt_s > 0.0f) || !Finite(c.default_frame_dt_s)) return bad("default_frame_dt_s", c.default_frame_dt_s, "> 0");
  if (!(c.min_gain > 0.0f) || !(c.max_gain >= c.min_gain) || !Finite(c.max_gain)) return bad("min_gain/max_gain", c.min_gain, "0 < min_gain <= max_gain");
  const SmoothingConfig& s = c.smoothing;
  if (!(s.min_cutoff_hz > 0.0f) || !Finite(s.min_cutoff_hz)) return bad("smoothing.min_cutoff_hz", s.min_cutoff_hz, "> 0");
  if (!(s.beta >= 0.0f) || !Finite(s.beta)) return bad("smoothing.beta", s.beta, ">= 0");
  if (!(s.d_cutoff_hz > 0.0f) || !Finite(s.d_cutoff_hz)) return bad("smoothing.d_cutoff_hz", s.d_cutoff_hz, "> 0");
  return Status::Ok();
}

Status ValidateModel(const SolverModel& m, const SolverConfig& config) {
  if (m.num_points < 1 || m.num_points > kMaxLandmarks) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: num_points = %d, must be 1..%d", m.num_points, kMaxLandmarks);
  }
  if (m.num_muscles < 1 || m.num_muscles > kMaxMuscles) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: num_muscles = %d, must be 1..%d", m.num_muscles, kMaxMuscles);
  }
  if (!m.landmark_index || !m.neutral_xyz || !m.lo || !m.hi || !m.evaluate) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: null %s", !m.landmark_index ? "landmark_index" : !m.neutral_xyz ? "neutral_xyz"
                         : !m.lo ? "lo" : !m.hi ? "hi" : "evaluate");
  }
  int mapped = 0;
  for (int k = 0; k < m.num_points; ++k) {
    const int li = m.landmark_index[k];
    if (li < -1 || li >= config.landmark_count) {
      return Status::Error(StatusCode::kInvalidArgument,
                           "solver model: landmark_index[%d] = %d, must be -1..%d (landmark_count - 1)", k, li,
                           config.landmark_count - 1);
    }
    if (li >= 0) ++mapped;
    for (int a = 0; a < 3; ++a) {
      if (!Finite(m.neutral_xyz[3 * k + a])) {
        return Status::Error(StatusCode::kInvalidArgument, "solver model: neutral_xyz[%d] is not finite", 3 * k + a);
      }
    }
    if (m.rigid_weight && (!Finite(m.rigid_weight[k]) || m.rigid_weight[k] < 0.0f)) {
      return Status::Error(StatusCode::kInvalidArgument, "solver model: rigid_weight[%d] = %g, must be finite and >= 0", k,
                           static_cast<double>(m.rigid_weight[k]));
    }
  }
  if (mapped < config.min_valid_landmarks) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "solver model: only %d feature points map to landmarks, config.min_valid_landmarks = %d", mapped,
                         config.min_valid_landmarks);
  }
  for (int i = 0; i < m.num_muscles; ++i) {
    if (!Finite(m.lo[i]) || !Finite(m.hi[i]) || !(m.lo[i] < m.hi[i])) {
      return Status::Error(StatusCode::kInvalidArgument, "solver model: muscle %d range [%g, %g] must be finite with lo < hi", i,
                           static_cast<double>(m.lo[i]), static_cast<double>(m.hi[i]));
    }
  }
  if (m.num_expressions < 0 || m.num_expressions > kMaxExpressions || (m.num_expressions > 0 && !m.expression_c)) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: num_expressions = %d (max %d) or null expression_c",
                         m.num_expressions, kMaxExpressions);
  }
  if (m.neutral_expression < -1 || m.neutral_expression >= m.num_expressions) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: neutral_expression = %d out of range", m.neutral_expression);
  }
  for (int i = 0; i < m.num_expressions * m.num_muscles; ++i) {
    if (!Finite(m.expression_c[i])) {
      return Status::Error(StatusCode::kInvalidArgument, "solver model: expression %d muscle %d is not finite",
                           i / m.num_muscles, i % m.num_muscles);
    }
  }
  if (m.num_action_units < 0 || m.num_action_units > kMaxActionUnits ||
      (m.num_action_units > 0 && (!m.au_number || !m.au_from_muscle))) {
    return Status::Error(StatusCode::kInvalidArgument, "solver model: num_action_units = %d (max %d) or null AU arrays",
                         m.num_action_units, kMaxActionUnits);
  }
  for (int i = 0; i < m.num_action_units * m.num_muscles; ++i) {
    if (!Finite(m.au_from_muscle[i]) || m.au_from_muscle[i] < 0.0f) {
      return Status::Error(StatusCode::kInvalidArgument, "solver model: au_from_muscle[%d] must be finite and >= 0", i);
    }
  }
  const int specials[3] = {m.eye_close_muscle_left, m.eye_close_muscle_right, m.jaw_open_muscle};
  for (int s : specials) {
    if (s < -1 || s >= m.num_muscles) {
      return Status::Error(StatusCode::kInvalidArgument, "solver model: eye/jaw muscle index %d out of range", s);
    }
  }
  return Status::Ok();
}

}  // namespace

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
  s.auto_neutral.Init(3 * s.L, solver_detail::AutoNeutral::Config());
  s.reading_ok = config.landmark_count == kIbugPoints && ReadingSlots(model, s.reading_slot);
  s.reading_active = s.reading_ok && config.fitted_expression_reading &&
                     config.method == SolverMethod::kBoundedLeastSquares &&
                     ExpressionReadingMatches(DefaultExpressionReading().key, model, s.class_expression);
  for (int k = 0; k < s.L; ++k) s.rigid_weight[k] = model.rigid_weight ? model.rigid_weight[k] : 1.0f;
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
        probe[m] = p == 0 ? s.rest[m] : p == 1 ? s.lo[m] : p == 2 ? s.hi[m] : 0.5f * (s.lo[m] + s.hi[m]);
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

void ContractionSolver::Reset() {
  if (!impl_) return;
  impl_->ResetTemporal();
  impl_->ResetNeutral();
  impl_->eyes.Reset();
}

Status ContractionSolver::SetCalibration(const PersonCalibration& cal) {
  if (!impl_) return Status::Error(StatusCode::kInvalidArgument, "solver: SetCalibration before Init");
  Impl& s = *impl_;
  if (cal.num_points != s.L || cal.num_muscles != s.M) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "calibration is for %d points / %d muscles, the rig has %d / %d", cal.num_points,
                         cal.num_muscles, s.L, s.M);
  }
  for (int i = 0; i < 3 * s.L; ++i) {
    if (cal.has_neutral && !Finite(cal.neutral_offset[i])) {
      return Status::Error(StatusCode::kInvalidArgument, "calibration: neutral_offset[%d] is not finite", i);
    }
  }
  for (int m = 0; m < s.M; ++m) {
    if (cal.has_gains && (!Finite(cal.gain[m]) || !(cal.gain[m] > 0.0f))) {
      return Status::Error(StatusCode::kInvalidArgument, "calibration: gain[%d] = %g must be > 0", m,
                           static_cast<double>(cal.gain[m]));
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

Status ContractionSolver::CalibrateNeutral(const Landmarks* frames, int num_frames, PersonCalibration* out) {
  if (!impl_) return Status::Error(StatusCode::kInvalidArgument, "solver: CalibrateNeutral before Init");
  if (!frames || num_frames < 1 || !out) {
    return Status::Error(StatusCode::kInvalidArgument, "CalibrateNeutral: need frames (got %d) and an output", num_frames);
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
    return Status::Error(StatusCode::kInvalidArgument, "CalibrateNeutral: none of the %d frames is usable", num_frames);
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

Status ContractionSolver::EstimateNeutral(const Landmarks* frames, int num_frames, PersonCalibration* out) {
  if (!impl_) return Status::Error(StatusCode::kInvalidArgument, "solver: EstimateNeutral before Init");
  if (!frames || num_frames < 1 || !out) {
    return Status::Error(StatusCode::kInvalidArgument, "EstimateNeutral: need frames (got %d) and an output", num_frames);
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
    return Status::Error(StatusCode::kInvalidArgument, "EstimateNeutral: none of the %d frames could be solved", num_frames);
  }
  std::sort(score.begin(), score.end());
  const size_t keep = std::max<size_t>(1, static_cast<size_t>(kAutoNeutralShare * score.size() + 0.5f));
  std::vector<Landmarks> least;
  for (size_t i = 0; i < keep; ++i) least.push_back(frames[score[i].second]);
  return CalibrateNeutral(least.data(), static_cast<int>(least.size()), out);
}

Status ContractionSolver::CalibrateGains(const Landmarks* frames, const int* expression_index, int num_frames,
                                         PersonCalibration* cal) {
  if (!impl_) return Status::Error(StatusCode::kInvalidArgument, "solver: CalibrateGains before Init");
  if (!frames || !expression_index || num_frames < 1 || !cal) {
    return Status::Error(StatusCode::kInvalidArgument, "CalibrateGains: need frames (got %d), labels and a calibration",
                         num_frames);
  }
  Impl& s = *impl_;
  if (cal->num_points != s.L || cal->num_muscles != s.M) {
    return Status::Error(StatusCode::kInvalidArgument, "CalibrateGains: calibration is for %d points / %d muscles, rig has %d / %d",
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
      status = Status::Error(StatusCode::kInvalidArgument, "CalibrateGains: frame %d expression index %d not in 0..%d", f, e,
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
    return Status::Error(StatusCode::kInvalidArgument, "CalibrateGains: none of the %d frames could be solved", num_frames);
  }
  for (int m = 0; m < kMaxMuscles; ++m) cal->gain[m] = 1.0f;
  for (int m = 0; m < s.M; ++m) {
    // A muscle the posed frames barely moved (relative to its range) keeps gain 1.
    const double floor = 1e-4 * s.range[m] * s.range[m];
    if (den[m] > floor && num[m] > 0.0) {
      cal->gain[m] = std::max(s.config.min_gain, std::min(s.config.max_gain, static_cast<float>(num[m] / den[m])));
    }
  }
  cal->has_gains = true;
  return Status::Ok();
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
  const InvalidReason reason = s.SolveFrame(lm, recent);
  if (reason != InvalidReason::kNone) {
    s.Hold(lm, reason, state);
    return Status::Ok();
  }
  // The unsmoothed solution is the next frame's prior and pose start.
  for (int m = 0; m < s.M; ++m) s.prev_c[m] = s.c_out[m];
  s.prev_pose = s.pose;
  s.prev_noise_var = s.noise_var;
  for (int j = 0; j < s.K; ++j) s.prev_identity[j] = s.identity[j];
  s.has_prev = true;
  if (s.config.method == SolverMethod::kBoundedLeastSquares) s.ComputeDisplacementFeatures();
  if (s.config.auto_neutral && !s.calibration.has_neutral && s.config.method == SolverMethod::kBoundedLeastSquares) {
    s.OfferAutoNeutral(lm.time_s);
  }
  if (s.reading_active) s.ScoreReading(s.displacement, s.score);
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
