#pragma once
// SolverConfig: every tunable of the ContractionSolver, with the defaults the docs quote
// (docs/solver.md). Validated once by ContractionSolver::Init.
#include <cstdint>

#include "myoface/core/ibug68.h"

namespace myoface {

/// How contractions are computed from landmarks.
enum class SolverMethod : uint8_t {
  /// Weak-perspective pose + bounded regularised least squares over all feature points,
  /// alternated a fixed number of times (the default).
  kBoundedLeastSquares = 0,
  /// The seed paper's eq. (4): one feature point per muscle, c_i = projection of that
  /// point's displacement onto its per-unit displacement b_ij * m_i, after a 2D
  /// similarity normalisation. No bounds, no 3D pose. A baseline for comparisons.
  kPaperEq4 = 1,
};

/// Short fixed name of a method ("lsq", "eq4").
const char* SolverMethodName(SolverMethod method);

/// The One Euro filter (Casiez, Roussel & Vogel, CHI 2012) applied to the solver's
/// outputs: contractions, pose quaternion, translation and scale.
struct SmoothingConfig {
  bool enabled = true;         ///< false: outputs are the raw per-frame solution.
  float min_cutoff_hz = 1.0f;  ///< Cutoff at rest; lower = less jitter, more lag.
  float beta = 0.05f;          ///< Speed coefficient; higher = less lag on fast motion.
  float d_cutoff_hz = 1.0f;    ///< Cutoff of the derivative estimate.
};

/// Tunables of the eye estimate.
struct EyeConfig {
  /// Below this openness the lid covers the pupil: no gaze (gaze_valid false).
  float gaze_min_openness = 0.3f;
  /// Auto-ranging of the open-eye aperture: it follows a rise with this time constant and
  /// a fall with the slow one (after the first warm_up_s of frames, with the fast one), so
  /// it settles on the person's usual open aperture (~ its 90th percentile) and a blink or
  /// a squint held for seconds barely moves it.
  float open_rise_s = 0.5f;
  float open_fall_s = 30.0f;
  float open_fall_warm_up_s = 1.5f;
  float warm_up_s = 5.0f;
  /// The closed aperture as a fraction of the open one until a lower one is seen; the
  /// closed level then follows the lowest apertures (falls at once, rises back slowly).
  float closed_fraction = 0.2f;
  float closed_rise_s = 60.0f;
  /// Eyeball radius as a fraction of the eye's corner-to-corner width, used when the
  /// model's pupil point gives none (the default rig: 13 / 26; a human eye ~12 / 28 mm).
  float eyeball_radius_of_width = 0.5f;
};

/// Solver tunables.
struct SolverConfig {
  SolverMethod method = SolverMethod::kBoundedLeastSquares;
  /// Landmarks per frame the rig's landmark_index refers to (68 for iBUG/dlib). A frame
  /// with a different count is rejected (InvalidReason::kCountMismatch).
  int landmark_count = kIbugPoints;
  /// Ridge weight on each contraction normalised by its range: lambda * (c_m / range_m)^2,
  /// in model units^2 (the residual is measured in model units, not pixels).
  float lambda = 1e-3f;
  /// Sparsity prior (expressions move few muscles at once): the MAP term of a prior
  /// that favours rest, weight sparsity * noise_var * P(|c_m - rest_m| / range_m), where
  /// noise_var is the landmark noise variance per coordinate (model units^2) estimated
  /// from the fit's own residual, so noise-free input gets no bias. P is the log penalty
  /// eps * log(1 + x / eps) (reweighted L1, Candes, Wakin & Boyd 2008): linear (L1,
  /// rate `sparsity`) near rest, flattening for large x so active muscles are not shrunk.
  /// 0 turns it off. See docs/solver.md for the derivation and the measured sweep.
  float sparsity = 40.0f;
  /// Largest landmark noise (pixels, 1 sd per coordinate) the priors are weighted with
  /// when displacements are measured from the person's own neutral (calibrated or
  /// automatic). The noise is estimated from the fit's residual, which on the rig's own
  /// faces is the noise, but on a real face is mostly the rig's misfit: uncapped, it
  /// inflates the priors until weaker muscles (levator labii alaeque nasi, the lid
  /// tightener) never leave rest. docs/solver.md, "Real faces".
  float prior_noise_cap_px = 1.0f;
  /// eps of the log penalty, as a fraction of the range; 0 = plain L1.
  float reweight_eps = 0.04f;
  /// Expression-informed sparsity prior: the rate of a muscle in the prototype of an
  /// expression the fitted reading reads with weight w_e is sparsity * (1 - (1 -
  /// expression_prior) * sum_e w_e [muscle in prototype e]) -- this fraction of it when
  /// the expression reads surely -- since muscles co-activate by expression. The reading
  /// comes from the landmarks' displacements, not the contractions; a cold frame where an
  /// expression reads is solved once more with these rates, a warm-started one takes them
  /// from the previous frame's reading. 1 = off (also on rigs without a fitted reading).
  /// docs/solver.md, "Real faces".
  float expression_prior = 0.03f;
  /// Share of the rig's expression prototypes a typical real posed expression reaches:
  /// the expression weights fit the contractions to the prototypes scaled by it, so such
  /// an expression reads with weight ~1 (the contractions themselves stay physical). 1 =
  /// the prototypes as they are. Fitted leave-one-person-out on real posed expressions
  /// (`myoface eval-real --fit-intensity`; docs/solver.md, "Real faces").
  float expression_intensity = 1.0f;
  /// Expression weights from the fitted reading (expression_reading.h: shrinkage LDA on the
  /// inner landmarks' displacement from the neutral in use, fitted on real posed
  /// expressions) when its tables were fitted for this rig; else, or when false, from the
  /// prototype fit above. docs/solver.md, "Real faces".
  bool fitted_expression_reading = true;
  /// Identity (face-shape) modes solved with a Gaussian prior jointly with pose and
  /// contractions on a cold frame with the rig's neutral, so a person's own shape (brows
  /// higher, a narrower mouth) is not read as expression; warm-started frames hold them.
  /// Not used with a calibrated neutral. docs/solver.md, "Real faces".
  bool identity = true;
  /// Least noise variance (model units^2) the identity prior is weighted with: the prior
  /// is sigma^2 * 0.5 * sum (a_j / sd_j)^2 like the sparsity prior's sigma^2 * P, and the
  /// floor keeps it on noise-free input (where the contractions then explain everything).
  float identity_noise_floor = 0.25f;
  /// A cold frame with the identity modes is solved again without them; the modes are
  /// kept only when they cut the residual by more than this many times the noise variance
  /// per mode (an F statistic: ~1 for modes that fit only noise; 2.5 is about the 99th
  /// percentile of F(11, 100), 11 modes and ~100 residual degrees of freedom). <= 0:
  /// always kept. docs/solver.md, "Real faces".
  float identity_test = 2.5f;
  /// Automatic neutral on video (no calibration set): a running robust estimate of the
  /// person's neutral from the least expressive frames, used once settled (~2 s of
  /// frames) and adapting slowly; FaceState::neutral_source says which neutral is in use.
  bool auto_neutral = true;
  /// The automatic neutral replaces the rig's neutral (and its identity modes) only while
  /// the pool supports it: each coordinate's pool median m is shrunk at this many of its
  /// standard errors se (from the pool's spread), m * (1 - (t se / m)^2)+, and at least
  /// auto_neutral_support of sum m^2 must survive. On the rig's own face the pool's
  /// offset is expression, different in every sample, and fails; a person's shape is the
  /// same in every sample and passes. 0 = no test. docs/solver.md, "Real faces".
  float auto_neutral_test = 3.0f;
  /// The share of the pool median's offset (sum m^2) the test (auto_neutral_test) must
  /// keep for the automatic neutral to be used: measured, <= 0.15 on the rig's own random
  /// faces (sigma 0..2 px), >= 0.61 on the development photos' people. 0 = used once
  /// settled.
  float auto_neutral_support = 0.25f;
  /// Temporal weight mu * ((c_m - c_prev_m) / range_m)^2 towards the previous frame
  /// (same units as lambda; a muscle's own data term is ~10..1000, so 5 is a mild pull).
  float mu = 5.0f;
  /// Iterations per frame after the initial rigid-weighted pose step; each re-evaluates
  /// the model at the current contractions (re-linearising rotation kinds).
  int alternations = 3;
  /// true: each iteration solves contractions and a pose increment together (joint
  /// Gauss-Newton, converges in 2-3 iterations); false: contractions alone, alternated
  /// with a rigid-weighted pose step (block coordinate descent, slower to converge).
  bool joint_pose = true;
  /// Iterations stop early once a step changes no contraction by more than this fraction
  /// of its range and the pose by less than this (radians, relative scale, model units).
  float convergence_tol = 1e-3f;
  /// Warm-started from the previous frame (joint_pose), the first Gauss-Newton step is
  /// the answer when it turns the head by less than this (radians), rescales it by less
  /// than this fraction and moves every rotation-kind muscle by less than this fraction
  /// of its range: the error left is of the order of the square of those. 0: always
  /// iterate to convergence_tol. docs/solver.md has the measured effect.
  float warm_step_tol = 0.02f;
  /// A warm-started frame whose answer moved some contraction by more than this fraction
  /// of its range from the previous frame's, turned the head by more than this (radians)
  /// or rescaled it by more than this fraction was a jump: the previous frame was a poor
  /// start (its temporal prior and the sparsity prior's weights pull towards the old face),
  /// so the frame is solved again cold and the cold answer is used. <= 0: never.
  float jump_tol = 0.2f;
  /// Gauss-Newton iterations of the pose step in each alternation.
  int pose_iterations = 3;
  /// Iteration cap of the bounded least-squares (active-set) solve.
  int qp_max_iterations = 200;
  /// Fewer valid landmarks than this -> InvalidReason::kTooFewLandmarks.
  int min_valid_landmarks = 10;
  /// Landmark spread (smaller side of the bounding box, and the minor axis) below this,
  /// in pixels -> InvalidReason::kDegenerateLandmarks.
  float min_face_size_px = 8.0f;
  /// After the last valid frame the held state stays for hold_time_s, then decays
  /// linearly to neutral over decay_time_s.
  float hold_time_s = 1.0f;
  float decay_time_s = 1.0f;
  /// Frame interval assumed when timestamps do not increase.
  float default_frame_dt_s = 1.0f / 30.0f;
  /// Per-muscle calibration gains are kept within [min_gain, max_gain].
  float min_gain = 0.25f;
  float max_gain = 4.0f;
  SmoothingConfig smoothing;
  EyeConfig eyes;
};

}  // namespace myoface
