#pragma once
// Accuracy evaluation of the solver on synthetic data made from the model itself: seeded
// random sparse contractions within the muscle ranges, random head poses, a face of a
// given pixel width, Gaussian landmark noise; the solver runs with the pose unknown.
// Used by `myoface eval-solver` and the solver's accuracy tests. Host only (in
// myoface_solver_host, not the board's myoface_solver): it allocates, and it is not meant
// for the per-frame path.
#include <cstdint>

#include "myoface/core/limits.h"
#include "myoface/core/status.h"
#include "myoface/solver/solver_config.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

/// What to draw.
struct AccuracyEvalConfig {
  int draws = 200;            ///< Independent synthetic frames.
  uint32_t seed = 1;          ///< Seed of the draws (same seed, same frames).
  float noise_px = 0.0f;      ///< Landmark noise sigma, pixels (each coordinate).
  bool frontal = false;       ///< Pose is exactly frontal (else uniform in the ranges).
  float yaw_max_deg = 30.0f;  ///< Yaw uniform in [-yaw_max, yaw_max].
  float pitch_max_deg = 20.0f;
  float roll_max_deg = 15.0f;
  float face_width_px = 200.0f;  ///< Width of the neutral face's landmarks in the image.
  /// Probability that a muscle is active in a draw (sparse, like real expressions); an
  /// active muscle gets a uniform value between its rest and its far bound.
  float active_probability = 0.25f;
  /// false: each draw is solved on its own (the solver is reset: a cold solve). true: the
  /// draws are consecutive video frames 1/30 s apart, each warm-started from the one
  /// before, so every frame is a jump in expression and pose (the worst case of video).
  bool video = false;
  /// true: the solver is calibrated (CalibrateNeutral) on the rig's own neutral, frontal and
  /// noise-free, before the draws, as with a person's neutral calibration.
  bool calibrated = false;
};

/// Averages over the draws.
struct AccuracyResult {
  int draws = 0;
  int invalid = 0;             ///< Draws the solver rejected (not in the averages).
  double contraction_mae = 0;  ///< Mean |c - c_true| / range over muscles and draws.
  double contraction_max = 0;  ///< Largest |c - c_true| / range seen.
  double pose_error_deg = 0;   ///< Mean angle of R_est * R_true^T, degrees.
  double pose_error_max_deg = 0;
  double reprojection_px = 0;  ///< Mean RMS distance of the fitted points to the
                               ///< noise-free true landmarks, pixels.
  double residual_px = 0;      ///< Mean FaceState::residual_px (to the noisy input).
  /// Per muscle: mean |c - c_true| / range over the draws, split by whether the muscle
  /// was active (away from rest) in the draw or at rest, and how many draws each.
  double muscle_mae_active[kMaxMuscles] = {};
  double muscle_mae_rest[kMaxMuscles] = {};
  int muscle_active_draws[kMaxMuscles] = {};
};

/// Runs the evaluation. `solver_config.smoothing` is turned off (it would lag the jumps
/// the draws make) and, unless `eval.video`, the solver is reset before each draw.
Status EvaluateSolverAccuracy(const SolverModel& model, const SolverConfig& solver_config,
                              const AccuracyEvalConfig& eval, AccuracyResult* result);

}  // namespace myoface
