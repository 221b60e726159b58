#include "face_shape.h"

#include <algorithm>

#include "myoface/core/math_constants.h"

namespace myoface::riggen {

double SmoothTable::operator()(double t) const {
  const size_t n = t_.size();
  if (t <= t_.front()) return v_.front();
  if (t >= t_.back()) return v_.back();
  size_t i = 0;
  while (i + 2 < n && t > t_[i + 1]) ++i;
  auto slope = [&](size_t k) {
    if (k == 0) return (v_[1] - v_[0]) / (t_[1] - t_[0]);
    if (k == n - 1) return (v_[n - 1] - v_[n - 2]) / (t_[n - 1] - t_[n - 2]);
    return (v_[k + 1] - v_[k - 1]) / (t_[k + 1] - t_[k - 1]);
  };
  const double h = t_[i + 1] - t_[i];
  const double s = (t - t_[i]) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v_[i] + (s3 - 2 * s2 + s) * h * slope(i) +
         (-2 * s3 + 3 * s2) * v_[i + 1] + (s3 - s2) * h * slope(i + 1);
}

// Half-widths and midline depths by height: bizygomatic width ~140 mm, jaw ~112 mm,
// forehead ~115 mm (adult averages, Farkas 1994); the forehead slopes back above the
// brows and the chin recedes below the lips.
FaceShape::FaceShape(const DefaultFaceParams& p)
    : p_(p),
      half_width_({-80, -50, -22, 0, 25, 45, 60, 80, 110}, {54, 56, 62, 68, 71, 70, 67, 63, 55}),
      midline_z_({-80, -62, -45, -30, -22, 0, 20, 38, 55, 75, 95, 110},
                 {-16, -7, -6, -2, 0, 0, -4, -8, -5, -10, -20, -30}) {
  eye_cx_ = p.eye_x;
  eye_cy_ = p.eye_y + 0.5 * (p.upper_lid_open - p.lower_lid_open);
  const double theta = std::asin(std::min(1.0, eye_cx_ / HalfWidth(eye_cy_)));
  // The lid apex sits 1 mm above the skin the socket would otherwise have there.
  eye_cz_ = SkinZ(eye_cx_, eye_cy_, theta) + 3.0 - p.lid_radius;
}

double FaceShape::Relief(double ax, double y) const {
  double r = 0;
  // Nose: a ridge from the nasion (y 47) to the tip (y 8), rounded under the tip down
  // to the nose base at y ~ 0 (nasal height ~50 mm, tip protrusion ~18 mm).
  double ridge_h = 0, ridge_s = 6;
  if (y >= 8 && y <= 50) {
    const double t = (y - 8) / 39.0;
    ridge_h = 3.5 + 14.5 * std::pow(std::max(0.0, 1 - t), 1.4);
    ridge_s = 5.0 + 3.0 * std::max(0.0, 1 - t);
  } else if (y < 8) {
    const double u = (8 - y) / 8.6;
    ridge_h = u < 1 ? 18.0 * std::sqrt(1 - u * u) : 0.0;
    ridge_s = 8.0;
  }
  r += ridge_h * std::exp(-0.5 * (ax / ridge_s) * (ax / ridge_s));
  r += 2.5 * Bump(ax, y, 0, 8, 5, 4);     // tip bulb
  r += 7.0 * Bump(ax, y, 14, 3, 4.5, 4);  // alae (nose width ~34 mm)
  // Brow ridges and glabella; sockets around the eyes.
  r += 5.0 * Bump(ax, y, 28, 54, 14, 5);
  r += 3.0 * Bump(ax, y, 0, 52, 8, 6);
  r -= 4.0 * Bump(ax, y, p_.eye_x, p_.eye_y + 1, 12, 9);
  // Cheekbones and cheeks.
  r += 6.0 * Bump(ax, y, 46, 22, 12, 11);
  r += 4.0 * Bump(ax, y, 35, -5, 16, 16);
  // Mouth: the dental arch pushes the lips forward; vermilion of both lips; the lips
  // roll in along the contact line; mentolabial sulcus and chin boss.
  const double m = p_.mouth_y;
  r += 7.0 * Bump(ax, y, 0, m - 2, 24, 14);
  r -= 0.8 * Bump(ax, y, 0, m + 12, 2.5, 6);  // philtrum
  r += 2.5 * Bump(ax, y, 0, m + 4, 16, 3);
  r += 3.5 * Bump(ax, y, 0, m - 5, 15, 4);
  r -= 2.0 * Bump(ax, y, 0, m, 20, 1.3);
  r -= 3.0 * Bump(ax, y, 0, m - 15, 14, 3.5);
  r += 7.0 * Bump(ax, y, 0, p_.chin_y + 19, 14, 8);
  return r;
}

double FaceShape::SkinZ(double ax, double y, double theta) const {
  const double fade = 1.0 - SmoothStep(50.0, 80.0, std::fabs(theta) * kRadToDeg);
  return midline_z_(y) - p_.side_depth * (1.0 - std::cos(theta)) + fade * Relief(ax, y);
}

// The lids lie on an ellipsoid of revolution about the x axis through the eye centre,
// so rotating them about that axis (blink, AU5, AU7) keeps them on it: the upper margin
// lands exactly on the lower one.
double FaceShape::LidZ(double ax, double y, double* weight) const {
  const double dx = ax - eye_cx_, dy = y - eye_cy_;
  const double e = std::sqrt((dx / 15.0) * (dx / 15.0) + (dy / 12.0) * (dy / 12.0));
  *weight = 1.0 - SmoothStep(1.0, 1.8, e);
  const double u = dx / p_.lid_length;
  const double rr = std::max(0.0, (1 - u * u) * p_.lid_radius * p_.lid_radius - dy * dy);
  return eye_cz_ + std::sqrt(rr);
}

double FaceShape::SurfaceZ(double ax, double y, double theta) const {
  const double skin = SkinZ(ax, y, theta);
  double w = 0;
  const double lid = LidZ(ax, y, &w);
  return w > 0 ? skin + w * (lid - skin) : skin;
}

double FaceShape::FrontZ(double ax, double y) const {
  const double theta = std::asin(std::min(1.0, ax / HalfWidth(y)));
  return SurfaceZ(ax, y, theta);
}

}  // namespace myoface::riggen
