#pragma once
// FaceShape: the analytic surface the default face mesh samples — a mask wrapped around
// the head (half-width and midline depth per height), plus Gaussian relief for the
// nose, brows, cheeks, lips and chin, and the lid ellipsoid over each eye. Evaluated on
// |x| only, so the mesh is mirror-symmetric bit for bit.
#include <cmath>
#include <vector>

#include "myoface/riggen/default_face.h"

namespace myoface::riggen {

/// A smooth curve through (t, value) knots (Catmull-Rom tangents, clamped at the ends).
class SmoothTable {
 public:
  SmoothTable(std::vector<double> t, std::vector<double> v) : t_(std::move(t)), v_(std::move(v)) {}
  /// Value at `t` (constant beyond the first/last knot).
  double operator()(double t) const;

 private:
  std::vector<double> t_, v_;
};

/// The face surface; all lengths in mm, frame as in default_face.h.
class FaceShape {
 public:
  explicit FaceShape(const DefaultFaceParams& p);

  /// Half-width of the mask at height y.
  double HalfWidth(double y) const { return half_width_(y); }
  /// Depth (z) of a point at |x| = ax, height y, wrap angle theta_rad (0 = front),
  /// without the lid ellipsoid.
  double SkinZ(double ax, double y, double theta_rad) const;
  /// SkinZ with the eye region replaced by the lid ellipsoid (what the mesh uses).
  double SurfaceZ(double ax, double y, double theta_rad) const;
  /// Depth of a frontal point (theta from ax and the half-width), with the lids.
  double FrontZ(double ax, double y) const;

  /// Eye (lid ellipsoid and eyeball) centre for the subject's left eye (x > 0).
  double eye_cx() const { return eye_cx_; }
  double eye_cy() const { return eye_cy_; }
  double eye_cz() const { return eye_cz_; }

 private:
  double Relief(double ax, double y) const;
  double LidZ(double ax, double y, double* weight) const;

  DefaultFaceParams p_;
  SmoothTable half_width_;
  SmoothTable midline_z_;
  double eye_cx_ = 0, eye_cy_ = 0, eye_cz_ = 0;
};

/// Gaussian bump exp(-((x-cx)/sx)^2/2 - ((y-cy)/sy)^2/2).
inline double Bump(double x, double y, double cx, double cy, double sx, double sy) {
  const double u = (x - cx) / sx, v = (y - cy) / sy;
  return std::exp(-0.5 * (u * u + v * v));
}

/// Hermite smoothstep of t clamped to [0, 1] between edge0 and edge1.
inline double SmoothStep(double edge0, double edge1, double t) {
  double s = (t - edge0) / (edge1 - edge0);
  s = s < 0 ? 0 : (s > 1 ? 1 : s);
  return s * s * (3 - 2 * s);
}

}  // namespace myoface::riggen
