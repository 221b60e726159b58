#pragma once
// SyntheticFace: a SolverModel built in code for the solver tests and benchmark, shaped
// like a real rig: 68 iBUG-ordered 3D feature points of a roughly 140 mm wide face, 30
// linear muscles with a random-but-structured basis (smooth Gaussian bumps around a
// non-rigid centre point, fixed seed; rigid points never move) and one rotation-kind
// "jaw" that rotates the lower face about a horizontal axis (nonlinear in c). Points
// follow docs/solver.md's model axes: x to the subject's left, y up, z out of the face.
#include <cstdint>
#include <vector>

#include "myoface/solver/solver_model.h"

namespace myoface::test {

/// Owns the arrays a SolverModel points into.
class SyntheticFace {
 public:
  static constexpr int kPoints = 68;
  static constexpr int kLinearMuscles = 30;
  static constexpr int kMuscles = kLinearMuscles + 1;  ///< The last one is the jaw.
  static constexpr int kJaw = kLinearMuscles;

  /// Builds the face; `seed` picks the random basis.
  explicit SyntheticFace(uint32_t seed = 7);
  SyntheticFace(const SyntheticFace&) = delete;
  SyntheticFace& operator=(const SyntheticFace&) = delete;

  /// The model view (valid while this object lives).
  const SolverModel& model() const { return model_; }

  /// Feature points at contraction c (no allocation), optionally with the Jacobian.
  void Evaluate(const float* c, float* xyz, float* jacobian) const;

  /// Expression vector e (row of expression_c).
  const float* expression(int e) const { return expression_c_.data() + e * kMuscles; }

  /// Index of the named expressions in the model.
  static constexpr int kNeutral = 0, kHappiness = 1, kSurprise = 3;

 private:
  static void EvaluateThunk(const void* ctx, const float* c, float* xyz, float* jac);

  std::vector<int> landmark_index_;
  std::vector<float> rigid_weight_, neutral_, lo_, hi_;
  std::vector<float> basis_;               // [m][k*3 + a]
  std::vector<float> jaw_weight_;          // [k]
  std::vector<std::vector<int>> nonzero_;  // [k] muscles with a non-zero basis at point k
  std::vector<float> expression_c_;
  std::vector<int> au_number_;
  std::vector<float> au_from_muscle_;
  SolverModel model_;
};

}  // namespace myoface::test
