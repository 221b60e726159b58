#pragma once
// SolverModel: what the solver needs to know about a rig, as plain non-owning arrays.
// The runtime fills it from a compiled rig (the feature-point rows of the influence
// tables); the solver never sees meshes, files or the rig format. Keeping this a plain
// struct of pointers keeps solver/ free of runtime/ (the dependency goes the other way).
#include <cstdint>

namespace myoface {

/// Evaluates the model's feature points at contraction vector c (length num_muscles):
/// writes positions xyz_out[k*3 + a] (model units) and, if jacobian_out is not null, the
/// derivative d xyz[k*3+a] / d c[m] into jacobian_out[(k*3 + a) * num_muscles + m].
/// Linear kinds give constant columns; rotation kinds give their tangent at the current
/// angle. Must not allocate.
using FeatureEvaluateFn = void (*)(const void* ctx, const float* c, float* xyz_out,
                                   float* jacobian_out);

/// A rig as the solver sees it. All pointers are owned by the caller and outlive the solver.
struct SolverModel {
  int num_points = 0;   ///< L feature points (<= kMaxLandmarks).
  int num_muscles = 0;  ///< M contraction parameters (<= kMaxMuscles).

  /// For each feature point, which incoming landmark drives it (iBUG-68 number), or -1.
  const int* landmark_index = nullptr;  // [L]
  /// Weight of each point in the rigid pose fit (1 for rigid points like the nose
  /// bridge and eye corners, small for points that move with expression).
  const float* rigid_weight = nullptr;  // [L]
  /// Neutral positions of the feature points, model units.
  const float* neutral_xyz = nullptr;  // [L*3]
  /// Bounds of each contraction.
  const float* lo = nullptr;  // [M]
  const float* hi = nullptr;  // [M]

  const void* evaluate_ctx = nullptr;
  FeatureEvaluateFn evaluate = nullptr;

  /// Named expressions as contraction vectors (row e: expression_c[e*M + m]).
  int num_expressions = 0;
  const float* expression_c = nullptr;  // [E*M]
  /// Index of the neutral expression in the list, or -1 if the rig lists none.
  int neutral_expression = -1;

  /// FACS action units: au_number[a], and au_from_muscle[a*M + m] >= 0, the share of
  /// muscle m's normalised contraction that drives AU a.
  int num_action_units = 0;
  const int* au_number = nullptr;         // [A]
  const float* au_from_muscle = nullptr;  // [A*M]

  /// Muscles that close the eyes (left, right) and open the jaw, or -1 when absent;
  /// eye_closure / jaw_open are these contractions normalised to their range.
  int eye_close_muscle_left = -1;
  int eye_close_muscle_right = -1;
  int jaw_open_muscle = -1;

  /// Feature points at the front pole of the left / right eyeball (the pupil at rest,
  /// looking straight ahead), or -1 when the rig has none; the eye model of gaze.
  int pupil_point_left = -1;
  int pupil_point_right = -1;
};

}  // namespace myoface
