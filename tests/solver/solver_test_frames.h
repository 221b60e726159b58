#pragma once
// Helpers for solver tests: render a SyntheticFace at a known contraction and pose into
// Landmarks, the way a detector would deliver them.
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "myoface/core/landmarks.h"
#include "synthetic_face.h"

namespace myoface::test {

/// A known head pose (degrees, pixels).
struct TruePose {
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  float scale = 1.4f;  ///< px per mm: the 140 mm face spans ~200 px.
  float tx = 320.0f, ty = 240.0f;
};

/// Model -> camera rotation of a pose (docs/solver.md convention).
Eigen::Matrix3f RotationOf(const TruePose& pose);

/// Renders the face at contraction c (length kMuscles) and pose, plus per-point offsets
/// (identity shape, model units, may be null) and Gaussian noise of sigma px.
void RenderFace(const SyntheticFace& face, const float* c, const TruePose& pose,
                const float* offset_xyz, float noise_px, std::mt19937* rng, Landmarks* out);

/// Rotation angle between two model->camera rotations, degrees.
float AngleBetweenDeg(const Eigen::Matrix3f& a, const float quat_wxyz[4]);

}  // namespace myoface::test
