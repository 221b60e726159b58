#pragma once
// Observability of a rig's muscles from 2D landmarks: the feature matrix A (2 rows, x
// and y, per iBUG-68 feature point; one column per muscle) of landmark displacement per
// unit contraction in a frontal orthographic view at neutral (rotation muscles: their
// tangent), as the runtime's solver binding evaluates it. Its singular values say
// whether every muscle can be recovered from the landmarks and how noise propagates.
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/rig.h"

namespace myoface::render {

/// Per-muscle figures (model units, e.g. mm).
struct MuscleObservability {
  std::string name;
  double column_norm = 0;       ///< |A_i|: landmark motion per unit contraction.
  double unique_norm = 0;       ///< 1/sqrt((A^T A)^-1_ii): the part no other muscle explains.
  double range = 0;             ///< hi - lo.
  double noise_gain = 0;        ///< sqrt((A^T A)^-1_ii): std of c_i per unit landmark noise.
  double max_rigid_motion = 0;  ///< Largest displacement of a rigid feature point over the range.
};

/// The whole report.
struct ObservabilityReport {
  int rows = 0;                        ///< 2 x landmarks used.
  int muscles = 0;                     ///< Columns.
  int rank = 0;                        ///< Numerical rank (sigma > 1e-6 sigma_max).
  std::vector<double> singular;        ///< Singular values of A, descending.
  double condition = 0;                ///< sigma_max / sigma_min of A (inf if rank-deficient).
  std::vector<double> singular_range;  ///< Singular values of A * diag(range).
  double condition_range = 0;          ///< Its condition number.
  std::vector<MuscleObservability> per_muscle;
};

/// Computes the report for `rig` (it must have feature points with iBUG numbers).
Status ComputeObservability(const Rig& rig, ObservabilityReport* out);

}  // namespace myoface::render
