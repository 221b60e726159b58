#pragma once
// Weak-perspective (scaled orthographic) head pose: u = s * R(rows 0,1) * X + t.
// Fitting is done in two stages: a closed-form affine camera (linear least squares on the
// 2x4 projection, then its 2x3 part projected onto s * orthonormal rows) when there is no
// previous pose, and Gauss-Newton on (rotation increment, scale, translation) started from
// the previous frame's pose. Weights let rigid points dominate, so that expression motion
// of the mouth and brows does not read as head motion.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace myoface::solver_detail {

/// A weak-perspective camera pose (model -> image).
struct WeakPose {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();  ///< Model -> camera rotation.
  float s = 0.0f;                                    ///< Pixels per model unit.
  Eigen::Vector2f t = Eigen::Vector2f::Zero();       ///< Image position of the model origin.
};

/// The points a pose is fitted to, as parallel arrays over n used points.
struct PoseFitInput {
  int n = 0;
  const int* point = nullptr;   ///< Model point index of used point i.
  const float* xyz = nullptr;   ///< Model points, [point*3 + a].
  const float* u = nullptr;     ///< Image x of used point i.
  const float* v = nullptr;     ///< Image y of used point i.
  const float* w = nullptr;     ///< Weight of used point i (>= 0).
};

/// Closed-form affine camera fit, projected onto a weak-perspective pose. Returns false
/// when the weighted points are degenerate (coplanar/collinear or too few).
bool FitAffinePose(const PoseFitInput& in, WeakPose* pose);

/// Gauss-Newton refinement of `pose` (in place). Returns the weighted RMS residual, px.
float RefinePose(const PoseFitInput& in, int iterations, WeakPose* pose);

/// Weighted 2D similarity (Umeyama) mapping model points' (x, -y) onto the image:
/// u = s * Rot(theta) * (x, -y) + t. Used by the eq. (4) baseline, which has no 3D pose.
bool FitSimilarity2d(const PoseFitInput& in, float* s, float* theta, Eigen::Vector2f* t);

}  // namespace myoface::solver_detail
