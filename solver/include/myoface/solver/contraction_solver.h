#pragma once
// ContractionSolver: landmarks -> head pose, muscle contractions, expression weights,
// action units (issue 4, docs/solver.md). Phases: Init() validates the model and config
// and allocates every workspace; calibration calls are set-up time; Solve() runs per frame
// and never allocates.
#include <memory>

#include "myoface/core/face_state.h"
#include "myoface/core/landmarks.h"
#include "myoface/core/status.h"
#include "myoface/solver/person_calibration.h"
#include "myoface/solver/solver_config.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

struct ExpressionReadingSet;

/// Work done on the last solved frame (diagnostics, benchmarks).
struct SolverStats {
  int iterations = 0;     ///< Gauss-Newton / alternation iterations run.
  int qp_iterations = 0;  ///< Active-set iterations summed over them.
  /// Every bounded solve of the frame reached its KKT point (BoxQp converged); false: at
  /// least one stopped at qp_max_iterations with a clamped, feasible but not optimal answer.
  bool converged = true;
  /// How many of the frame's bounded solves stopped at qp_max_iterations (0 when
  /// `converged`): a count, so a caller can total them over a run and see how often an
  /// answer that is feasible but not optimal was used.
  int qp_unconverged = 0;
  /// The frame was warm-started, its answer had jumped from the previous frame's by more
  /// than SolverConfig::jump_tol, and it was solved again cold (iterations include both).
  bool cold_resolve = false;
  /// The frame was solved again with the expression-informed prior (SolverConfig::
  /// expression_prior): a cold frame where an expression read (iterations include both).
  bool informed_resolve = false;
};

/// Share of a person's frames EstimateNeutral takes as their neutral: the least
/// expressive 15 % (posed-expression sets hold about one neutral photo in seven; ordinary
/// video holds far more neutral frames than that).
constexpr float kAutoNeutralShare = 0.15f;

/// Per-frame solver from 2D landmarks to a FaceState. Not thread-safe; one per camera.
class ContractionSolver {
 public:
  ContractionSolver();
  ~ContractionSolver();
  ContractionSolver(const ContractionSolver&) = delete;
  ContractionSolver& operator=(const ContractionSolver&) = delete;
  ContractionSolver(ContractionSolver&&) noexcept;
  ContractionSolver& operator=(ContractionSolver&&) noexcept;

  /// Validates `model` (sizes within limits.h, bounds lo < hi, indices in range, finite
  /// neutral) and `config`, and allocates the workspaces. The model's arrays must outlive
  /// the solver. May be called again to re-initialise.
  Status Init(const SolverModel& model, const SolverConfig& config);
  /// True after a successful Init.
  bool initialized() const;

  /// Calibrated neutral from frames of the person's neutral face (any moderate head pose):
  /// each frame's landmarks are pose-normalised into model space and the per-coordinate
  /// median over frames is the person's neutral. Fills out->neutral_offset (keeps gains).
  /// Frames that fail validation are skipped; fails if none is usable. Set-up time: may
  /// allocate. Does not change the solver's calibration (call SetCalibration).
  Status CalibrateNeutral(const Landmarks* frames, int num_frames, PersonCalibration* out);

  /// Automatic neutral from unlabelled frames of one person (photos, or a video's frames):
  /// each frame is solved with the solver's current neutral, the least expressive share
  /// (`kAutoNeutralShare`, at least one frame) by the sum of normalised contractions is
  /// kept, and their robust neutral is made as CalibrateNeutral makes it. Set-up time: may
  /// allocate. Does not change the solver's calibration.
  Status EstimateNeutral(const Landmarks* frames, int num_frames, PersonCalibration* out);

  /// Per-muscle gains from posed frames: frame f shows the rig's expression
  /// expression_index[f]. The frames are solved with `cal`'s neutral and unit gains, and
  /// each muscle's gain is the least-squares scale mapping its solved contractions onto
  /// the expressions' values (muscles no posed expression uses keep gain 1).
  Status CalibrateGains(const Landmarks* frames, const int* expression_index, int num_frames,
                        PersonCalibration* cal);

  /// Uses `cal` from now on (checks it matches the model). Resets the temporal state.
  Status SetCalibration(const PersonCalibration& cal);
  /// Back to the model's neutral (similarity/pose-normalised, FaceState::calibrated false).
  void ClearCalibration();
  /// The calibration in use (has_neutral false when none).
  const PersonCalibration& calibration() const;

  /// Solves one frame into *state. Returns an error only for misuse (not initialised,
  /// null state); a bad frame is an OK return with state->valid == false and the reason,
  /// the held (decaying) previous state, and never a NaN. Does not allocate.
  Status Solve(const Landmarks& landmarks, FaceState* state);

  /// Forgets the previous frame (pose, contractions, filters, held state).
  void Reset();

  /// The last solved frame's expression features: each reading point's displacement from
  /// the neutral in use (model x, y), then each muscle's contraction as a signed fraction
  /// of its range from rest. Writes them to out[0..n) when capacity >= n; returns n.
  int ExpressionFeatures(float* out, int capacity) const;

  /// The fitted reading's tables from now on (the expression weights and the
  /// expression-informed prior); nullptr: the compiled-in ones (DefaultExpressionReading).
  /// `set` must be made for this model (ExpressionReadingMatches, else an error and the
  /// tables in use stay) and outlive its use. For evaluations that re-fit the reading
  /// (eval-real, leave-one-person-out). Set-up time.
  Status SetExpressionReading(const ExpressionReadingSet* set);

  /// Work done on the last frame.
  SolverStats last_stats() const;

  /// The configuration in use.
  const SolverConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace myoface
