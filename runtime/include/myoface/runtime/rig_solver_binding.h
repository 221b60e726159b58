#pragma once
// RigSolverBinding: presents a loaded rig to the solver as a SolverModel (solver/ knows
// nothing of rigs). It gathers the feature-point rows of the influence tables into the
// arena at Init so that evaluating positions and the Jacobian per frame touches only L
// points, not the mesh, and allocates nothing.
#include <cstddef>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig.h"
#include "myoface/solver/solver_model.h"

namespace myoface {

/// Choices for the binding.
struct RigSolverBindingOptions {
  /// Pose-fit weight of feature points not marked rigid (rigid points get 1).
  float nonrigid_weight = 0.1f;
};

/// Fills a SolverModel from a Rig and serves its evaluate callback.
class RigSolverBinding {
 public:
  /// An unbound binding; call Init.
  RigSolverBinding() = default;
  // The model's evaluate_ctx points at this object, so it must not be copied or moved.
  RigSolverBinding(const RigSolverBinding&) = delete;
  RigSolverBinding& operator=(const RigSolverBinding&) = delete;

  /// Arena bytes Init takes for `rig` at worst over the address the arena's free space
  /// starts at (Arena::MeasureWorstCase over Init itself). Exact: enough wherever the
  /// arena starts, one byte fewer fails somewhere.
  static std::size_t ArenaBytes(const Rig& rig);

  /// Builds the model: every feature point (landmark_index = its iBUG number or -1), rigid
  /// weights, neutral positions, ranges, expressions (neutral = the one named "neutral"),
  /// the AU table (each AU driven equally by the muscles listing it), the eye-closing
  /// muscles (AU 45 or a name containing "blink"/"palpebral"; side from a _L/_R suffix,
  /// both sides without one) and the jaw (a rotation muscle with AU 26 or 27).
  /// `rig` must outlive the binding. Given a measuring arena (Arena::Measuring) it only
  /// makes its allocations and leaves the binding unbound.
  Status Init(const Rig& rig, Arena* arena, const RigSolverBindingOptions& options = {});

  /// The model; valid after a successful Init, pointing into the arena.
  const SolverModel& model() const { return model_; }

  /// Feature positions (and Jacobian) at c: exactly the Deformer's kTables result at the
  /// feature vertices; the Jacobian is exact for the linear kinds, chained through the
  /// rotations that follow them, and the tangent of each rotation at its current angle.
  void Evaluate(const float* c, float* xyz_out, float* jacobian_out) const;

 private:
  static void EvaluateThunk(const void* ctx, const float* c, float* xyz_out, float* jacobian_out);

  const Rig* rig_ = nullptr;
  SolverModel model_;
  int num_points_ = 0;
  int num_muscles_ = 0;
  int num_rotations_ = 0;
  // Point k's linear muscles are linear_muscle_[linear_start_[k] .. linear_start_[k+1])
  // (ascending) with displacements linear_d_[3 * entry]; its rotations (indices into the
  // rotation arrays, rig order) rotation_index_[rotation_start_[k] .. [k+1]).
  const int* linear_start_ = nullptr;     // [L+1]
  const int* linear_muscle_ = nullptr;    // [entries]
  const float* linear_d_ = nullptr;       // [entries*3]
  const int* rotation_start_ = nullptr;   // [L+1]
  const int* rotation_index_ = nullptr;   // [rotation entries]
  const int* rotation_muscle_ = nullptr;  // [R] muscle index of each rotation, rig order
  const float* rotation_w_ = nullptr;     // [R*L] weight of point k in rotation r
  const float* rotation_axis_ = nullptr;  // [R*3] unit axes
};

}  // namespace myoface
