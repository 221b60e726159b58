#pragma once
// The contraction solver's private state, shared by its translation units:
//   contraction_solver.cpp        the public calls, Solve(), the frame's outputs (expressions,
//                                 action units, derived values);
//   solver_init.cpp               config and model checks, Init() and its model probes;
//   solver_normal_equations.cpp   one frame's fit (pose, contractions, identity, eq. 4);
//   solver_temporal.cpp           state between frames (automatic neutral, filters, hold);
//   solver_calibration.cpp        the person's neutral and gains.
// Internal to solver/src: not installed, Eigen allowed.
#include "myoface/solver/contraction_solver.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "auto_neutral.h"
#include "box_qp.h"
#include "eigen_types.h"
#include "expression_fit.h"
#include "identity_basis.h"
#include "myoface/core/math_constants.h"
#include "myoface/solver/expression_reading.h"
#include "myoface/solver/eye_estimator.h"
#include "myoface/solver/one_euro_filter.h"
#include "weak_perspective_pose.h"

namespace myoface {

using solver_detail::BoxQp;
using solver_detail::ExpressionFit;
using solver_detail::MatM;
using solver_detail::PoseFitInput;
using solver_detail::VecM;
using solver_detail::WeakPose;

// Model axes: x to the subject's left (image right when frontal), y up, z out of the face
// towards the camera. Camera axes: x right, y down, z forward. A frontal face therefore
// has R(model->camera) = diag(1, -1, -1); head yaw/pitch/roll are measured from it.
inline const Eigen::Matrix3f kFrontal = Eigen::Vector3f(1.0f, -1.0f, -1.0f).asDiagonal();

inline void PoseToHeadPose(const WeakPose& pose, HeadPose* out) {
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

inline bool Finite(float v) { return std::isfinite(v); }

struct ContractionSolver::Impl {
  SolverModel model;
  SolverConfig config;
  int L = 0, M = 0;

  // Per-muscle constants.
  float lo[kMaxMuscles] = {}, hi[kMaxMuscles] = {}, range[kMaxMuscles] = {}, rest[kMaxMuscles] = {};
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

  // The reading's tables in use (SetExpressionReading; default: the compiled-in ones).
  const ExpressionReadingSet* reading_set = nullptr;

  // The expression-informed prior (SolverConfig::expression_prior). proto_side[c][m]: the
  // side of its range class c's prototype moves muscle m to (+1 above rest, -1 below, 0
  // not in it). rate_scale[0 / 1][m]: the factor on muscle m's prior rate above / below
  // rest in the solve under way (1: the plain prior); read_scale: the factors of the last
  // reading (this frame's after ReadExpressionPrior; the next warm-started frame uses
  // them), read_scale_valid when they are not all 1.
  bool informed = false;
  signed char proto_side[kReadingClasses][kMaxMuscles] = {};
  float rate_scale[2][kMaxMuscles] = {};
  float read_scale[2][kMaxMuscles] = {};
  bool read_scale_valid = false;

  // reading_active, class_expression and the prior's prototype sides for the tables of
  // reading_set; class_expr null: they do not match the rig (no fitted reading).
  void SetUpReading(const int* class_expr);

  // read_scale from the reading's class scores `scores`: 1 - (1 - expression_prior) *
  // sum_e w_e [m in prototype e on that side]. True when an expression reads (the top
  // class is not neutral) and so lowers some rate.
  bool ReadExpressionPrior(const float* scores);

  // This frame, solved again from its answer (pose, contractions, identity held) with the
  // rates of read_scale and the noise estimate of the plain solve: up to `alternations`
  // Gauss-Newton iterations, each prior linearised at the iterate (majorise-minimise).
  InvalidReason RefineWithExpressionPrior();

  // The automatic neutral (video): in use once settled, unless a calibration is set.
  solver_detail::AutoNeutral auto_neutral;
  bool auto_active = false;
  float auto_sample[kMaxLandmarks * 3] = {};

  bool IdentityInUse() const {
    return K > 0 && config.identity && !calibration.has_neutral && !auto_active;
  }

  // The used landmark i back in model space at the solved pose, as an offset from the
  // rig's neutral point: in model axes within the image plane (depth is not observed).
  Eigen::Vector3f BackProjectedOffset(int i) const;

  // Offset of feature point k's person neutral from the rig's neutral (model units): the
  // calibrated or automatic neutral, else none. Not the identity modes' shape: their split
  // of a stranger's displacement into shape and expression is the priors' guess (a raised
  // brow is partly "brows sit higher"), while the reading, fitted on many people, has
  // learnt from its within-class spread which directions are a person's shape; read from
  // the rig's neutral it does better (docs/solver.md, "Real faces").
  Eigen::Vector3f NeutralOffset(int k) const;

  // The expression reading's landmark features of this frame: each reading point's
  // displacement from the person's neutral (or the rig's), model x and y (a missing point
  // reads 0).
  void ComputeDisplacementFeatures();

  // Offers this frame's shape (landmarks back into model space at the solved pose, minus
  // the rig's neutral) and expressiveness to the automatic neutral.
  void OfferAutoNeutral(double time_s);

  SolverStats stats;
  // Result of the last SolveFrame.
  float c_out[kMaxMuscles] = {};
  WeakPose pose;
  float residual_px = 0.0f;

  // Temporal state.
  bool has_prev = false;  // prev_c / prev_pose are from a recent valid frame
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

  PoseFitInput PoseInput(const float* weights) const;

  void ResetNeutral();

  void ResetTemporal();

  void ConfigureFilters();

  // Calls the model and adds the person's neutral offsets (c_raw = c_out / gain).
  void Evaluate(const float* c_output_units, bool with_jacobian);

  // Checks the frame and gathers the valid feature points.
  InvalidReason Gather(const Landmarks& lm);

  // Bounded solves per Gauss-Newton iteration while two-sided muscles cross rest.
  static constexpr int kSidePasses = 3;

  // Pose + bounded least squares. A rigid-weighted pose step starts each frame; then each
  // of the fixed number of iterations re-evaluates the model at the current c (rotation
  // kinds re-linearised) and solves the bounded problem, either for the contractions and a
  // pose increment together (joint Gauss-Newton, the default) or for the contractions
  // alone followed by another pose step (plain alternation). Reads prev_* when use_prev.
  // `refine`: start from the current answer instead (RefineWithExpressionPrior).
  InvalidReason SolveLeastSquares(bool use_prev, bool refine = false);

  // sum_i w_fit ((u_i - t) / s - (R X_i)_xy)^2 at the current pose and xyz: the data term
  // of the contraction step, in model units (as BuildSystem's rss).
  float WeightedRss() const;

  // The normal equations of the linearised system at (c_out, pose), residuals in model
  // units. Per used point k the two image rows are
  //   a = sqrt(w) [R2 J_k / gain | P_k],   target sqrt(w) ((u - t)/s - R2 X_k) + a_c . c_cur
  // with P_k the derivative of the projection by the pose increment (joint only). A muscle
  // moves only the points near it, so each point's rows are gathered over the muscles
  // whose Jacobian entries there are non-zero and H = sum a'a is accumulated from those
  // short rows: the cost is sum_k (nnz_k + 6)^2 instead of 2L (M + 6)^2.
  float BuildSystem(bool joint, float mu);

  // The sparsity prior for this iteration, linearised at c_ref (majorise-minimise for the
  // log penalty): a linear term weight / (1 + |c_ref - rest| / (range eps)) * sign * c / range,
  // which the box QP takes exactly (with a one-sided range the sign is fixed; a
  // two-sided one is solved on the side it is on). Sets the QP's bounds (q_lo, q_hi).
  void AddSparsity(float weight, const float* c_ref);

  // The seed paper's eq. (4) after a 2D similarity normalisation onto the neutral.
  InvalidReason SolveEq4();

  float Residual() const;

  InvalidReason SolveFrame(const Landmarks& lm, bool use_prev);

  // A cold frame with the identity modes is solved again without them, and the simpler
  // answer kept unless the modes explain clearly more than noise would (an F test: the
  // drop in residual per mode against the noise variance of the fit with them, the
  // variance floored at identity_noise_floor). A stranger's shape (brows millimetres
  // higher, a narrower mouth) passes by far; on a face the rig's neutral already explains
  // (the rig's own frames) the modes would only take up noise and part of the expression.
  InvalidReason SolveChoosingIdentity(bool use_prev);

  // The warm-started answer (c_out, pose) against the previous frame's (SolverConfig::
  // jump_tol). Warm-started, the temporal prior pulls towards prev_c and the sparsity
  // prior is linearised there with the previous frame's noise level: right for a face that
  // moves a little, biased for one that jumped (a blink closing in two frames, a new head
  // pose), which the cold solve has no reason to be.
  bool Jumped() const;

  static float Normalised(float c, float rest_value, float hi_value);

  void FillNeutralSource(FaceState* st) const;

  // The fitted reading's class scores of displacements `d`, from the table of the neutral
  // in use.
  void ScoreReading(const float* d, float* out) const;

  // Expression weights from the reading's class scores (the fitted reading) or from the
  // contractions (the prototype fit, on a rig the reading was not fitted for).
  void FillExpressions(const float* scores, FaceState* st);

  // Expression weights, AUs and the eye/jaw scalars from state->contraction and the
  // reading's scores.
  void FillDerived(const float* scores, FaceState* st);

  // A frame that could not be solved: the held, decaying last valid state (or neutral).
  void Hold(const Landmarks& lm, InvalidReason reason, FaceState* st);

  void Smooth(float dt, bool fresh);
};

}  // namespace myoface
