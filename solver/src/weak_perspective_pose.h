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
  float s = 0.0f;                                   ///< Pixels per model unit.
  Eigen::Vector2f t = Eigen::Vector2f::Zero();      ///< Image position of the model origin.
};

/// The points a pose is fitted to, as parallel arrays over n used points.
struct PoseFitInput {
  int n = 0;
  const int* point = nullptr;  ///< Model point index of used point i.
  const float* xyz = nullptr;  ///< Model points, [point*3 + a].
  const float* u = nullptr;    ///< Image x of used point i.
  const float* v = nullptr;    ///< Image y of used point i.
  const float* w = nullptr;    ///< Weight of used point i (>= 0).
};

/// Closed-form affine camera fit, projected onto a weak-perspective pose. Returns false
/// when the weighted points are degenerate (coplanar/collinear or too few).
bool FitAffinePose(const PoseFitInput& in, WeakPose* pose);

/// Gauss-Newton refinement of `pose` (in place). Returns the weighted RMS residual, px.
float RefinePose(const PoseFitInput& in, int iterations, WeakPose* pose);

/// The pose columns of a point's two image rows for an increment (rotation w, scale,
/// shift) of a weak-perspective pose: with Y = R X,
///   j_u = [0, k Yz, -k Yy, Yx, 1, 0],  j_v = [-k Yz, 0, k Yx, Yy, 0, 1]
/// (d(w x Y)/dw rows x and y, then scale and shift), k the factor of the rotation columns
/// (the pixel scale in RefinePose's image-space step, 1 in the solver's model units).
/// Their 6 x 6 block sum w (j_u j_u' + j_v j_v') is a fixed pattern of the weighted
/// moments of Y, so a fit sums 9 moments per point instead of two 6 x 6 outer products
/// and expands them once.
struct PoseMoments {
  double w = 0, x = 0, y = 0, z = 0, xx = 0, yy = 0, zz = 0, xz = 0, yz = 0;
  /// One point: weight and Y; the products are formed in T (the caller's precision).
  template <typename T>
  void Add(T weight, T yx, T yy_, T yz_) {
    w += weight;
    x += weight * yx;
    y += weight * yy_;
    z += weight * yz_;
    xx += weight * yx * yx;
    yy += weight * yy_ * yy_;
    zz += weight * yz_ * yz_;
    xz += weight * yx * yz_;
    yz += weight * yy_ * yz_;
  }
  /// sum w (j_u j_u' + j_v j_v'): the lower triangle, or the whole matrix if `full`.
  Eigen::Matrix<double, 6, 6> Block(double k, bool full) const;
};

/// out += j_u a + j_v b (j_u, j_v as for PoseMoments, Y = (yx, yy, yz)): one point's term
/// of a pose gradient (a, b its weighted residuals) or of a muscle-pose cross column (a, b
/// the muscle's two row entries).
template <typename T>
inline void AddPoseColumn(T k, T yx, T yy, T yz, T a, T b, T* out) {
  out[0] -= k * yz * b;
  out[1] += k * yz * a;
  out[2] += k * (yx * b - yy * a);
  out[3] += yx * a + yy * b;
  out[4] += a;
  out[5] += b;
}

/// Weighted 2D similarity (Umeyama) mapping model points' (x, -y) onto the image:
/// u = s * Rot(theta) * (x, -y) + t. Used by the eq. (4) baseline, which has no 3D pose.
bool FitSimilarity2d(const PoseFitInput& in, float* s, float* theta, Eigen::Vector2f* t);

}  // namespace myoface::solver_detail
