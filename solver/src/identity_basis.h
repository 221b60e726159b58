#pragma once
// The identity (face-shape) basis: how people's neutral faces differ from the rig's, as a
// few symmetric displacement modes of the feature points (brow height, mouth width, eye
// opening, ...), each with its spread among adults. The solver fits them with a Gaussian
// prior jointly with pose and contractions on a cold frame, so a stranger's own shape is
// not read as expression (docs/solver.md, "Real faces").
#include "myoface/core/limits.h"
#include "myoface/solver/solver_model.h"

namespace myoface::solver_detail {

/// Most identity modes the basis holds.
constexpr int kMaxIdentityModes = 12;

/// The modes, built once from the model's neutral feature points.
struct IdentityBasis {
  int num_modes = 0;
  /// Displacement of point k by one unit of mode j, model units: [(j * L + k) * 3 + a].
  float basis[kMaxIdentityModes * kMaxLandmarks * 3] = {};
  /// Standard deviation of each mode's coefficient among adults (model units, mm).
  float sd[kMaxIdentityModes] = {};
  /// The modes that move point k: modes[start[k] .. start[k + 1]), ascending.
  int start[kMaxLandmarks + 1] = {};
  int modes[kMaxLandmarks * kMaxIdentityModes] = {};
};

/// Builds the basis for a rig whose feature points map to iBUG-68 landmarks (landmark
/// count 68); any other numbering gets no modes (num_modes = 0). The model is in mm.
void BuildIdentityBasis(const SolverModel& model, int landmark_count, IdentityBasis* out);

}  // namespace myoface::solver_detail
