#pragma once
// Direct, table-free evaluation of each muscle kind: the displacement of one point for one
// unit of contraction, straight from the formulas in docs/model-format.md. The compiler
// evaluates these once per vertex on the neutral mesh to build the influence tables; the
// sequential deformation mode and the benchmark's "direct per-frame" baseline call them
// every frame, as the original Parke–Waters program did.
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/muscle_kind.h"

namespace myoface {

/// The geometric parameters of one muscle, as plain floats (the same fields as
/// MuscleSource; which ones matter depends on `kind`). Stored verbatim in the compiled rig.
struct MuscleParams {
  MuscleKind kind = MuscleKind::kLinear;
  float attachment[3] = {0, 0, 0};  ///< V1 / A: bone end (linear, geoface), start (radial).
  float insertion[3] = {0, 0, 0};   ///< V2 / I: skin end (linear, geoface), end (radial).
  float zone_deg = 0;               ///< Omega (linear, geoface), degrees.
  float fall_start = 0;             ///< Rs / fs (linear, geoface).
  float fall_end = 0;               ///< Rf / fe (linear, geoface).
  float radius = 0;                 ///< r_i (radial).
  float center[3] = {0, 0, 0};      ///< Sphincter centre.
  float axis_x[3] = {0, 0, 0};      ///< Sphincter first semi-axis direction.
  float normal[3] = {0, 0, 0};      ///< Sphincter plane normal.
  float semi_a = 0;                 ///< Sphincter semi-axis along axis_x.
  float semi_b = 0;                 ///< Sphincter semi-axis along normal x axis_x.
  float pivot[3] = {0, 0, 0};       ///< Rotation pivot.
  float axis[3] = {0, 0, 0};        ///< Rotation axis (any length > 0; normalised on use).
  float degrees_per_unit = 0;       ///< Rotation angle per unit contraction.
};

/// The one check of a muscle's kind, range and geometry: the source validator
/// (ValidateRigSource, before compiling) and the .myo loader (LoadRig, before a board uses
/// the tables) both call it, so a rig the compiler accepts is one the loader accepts and
/// the kernels below never divide by zero. `has_group`: the muscle has a vertex group.
/// kInvalidArgument with a message that names the field ("zone_deg = 90 must lie in (0,
/// 90)"); the caller prefixes which muscle it is.
Status CheckMuscleParams(const MuscleParams& p, float range_lo, float range_hi,
                         GroupMode group_mode, bool has_group);

/// Waters linear muscle, seed eq. (1)-(2), with the pi/2 and 1/Rs of the published model.
void LinearMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]);
/// Radial muscle, seed eq. (3): cos(pi/2 |r|/r_i) * (insertion - attachment) inside r_i.
void RadialMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]);
/// The original Parke–Waters program's kernel: (cos mu / cos Omega - 1) * r * (A - P).
void GeofaceMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]);
/// Elliptical sphincter: in-plane pull towards the centre, -cos(e pi/2) * in-plane offset.
void SphincterMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]);

/// Dispatches on `m.kind` to the kernels above. For kRotation (not a displacement field)
/// it writes zero; use RotatePoint instead.
void MuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]);

/// Rotates `p` about the axis `axis_unit` (unit length) through `pivot` by `angle_rad`
/// (right-handed), exactly (Rodrigues' formula); `out` may alias `p`.
void RotatePoint(const float pivot[3], const float axis_unit[3], float angle_rad, const float p[3],
                 float out[3]);

}  // namespace myoface
