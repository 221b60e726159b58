#pragma once
// The muscle formulas of docs/model-format.md written a second time, in double precision,
// for the tests: the runtime's kernels are never called to produce expected values.
#include <algorithm>
#include <array>
#include <cmath>

#include "myoface/runtime/rig_source.h"

namespace myoface::test {

using D3 = std::array<double, 3>;
constexpr double kPi = 3.14159265358979323846;

inline D3 Sub(const Vec3f& a, const Vec3f& b) {
  return {double(a[0]) - b[0], double(a[1]) - b[1], double(a[2]) - b[2]};
}
inline double Dot(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double Len(const D3& a) { return std::sqrt(Dot(a, a)); }

// Seed eq. (1)-(2) with the published pi/2 and 1/Rs.
inline D3 RefLinear(const MuscleSource& m, const Vec3f& p) {
  const D3 v = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double d = Len(v);
  if (d == 0.0 || d > m.fall_end) return {0, 0, 0};
  const double mu = std::acos(std::max(-1.0, std::min(1.0, Dot(v, mv) / (d * Len(mv)))));
  if (mu > m.zone_deg * kPi / 180.0) return {0, 0, 0};
  const double r = d < m.fall_start
                       ? std::cos((1.0 - d / m.fall_start) * kPi / 2)
                       : std::cos((d - m.fall_start) / (m.fall_end - m.fall_start) * kPi / 2);
  const double a = std::cos(mu);
  return {a * r * -v[0] / d, a * r * -v[1] / d, a * r * -v[2] / d};
}

// ../shared/reference/waters-face/README.md
inline D3 RefGeoface(const MuscleSource& m, const Vec3f& p) {
  const D3 v = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double d = Len(v);
  const double cos_mu = d > 0 ? Dot(v, mv) / (d * Len(mv)) : 0;
  const double cos_zone = std::cos(m.zone_deg * kPi / 180.0);
  if (!(d > 0) || cos_mu < cos_zone || d > m.fall_end) return {0, 0, 0};
  const double r =
      d < m.fall_start ? 1.0 : std::cos(kPi / 2 * (d - m.fall_start) / (m.fall_end - m.fall_start));
  const double k = (cos_mu / cos_zone - 1.0) * r;
  return {-k * v[0], -k * v[1], -k * v[2]};
}

// Seed eq. (3).
inline D3 RefRadial(const MuscleSource& m, const Vec3f& p) {
  const D3 r = Sub(p, m.attachment), mv = Sub(m.insertion, m.attachment);
  const double len = Len(r);
  if (len > m.radius) return {0, 0, 0};
  const double b = std::cos(kPi / 2 * len / m.radius);
  return {b * mv[0], b * mv[1], b * mv[2]};
}

inline D3 RefSphincter(const MuscleSource& m, const Vec3f& p) {
  D3 n = {m.normal[0], m.normal[1], m.normal[2]};
  const double nl = Len(n);
  for (double& x : n) x /= nl;
  D3 u = {m.axis_x[0], m.axis_x[1], m.axis_x[2]};
  const double un = Dot(u, n);
  for (int a = 0; a < 3; ++a) u[a] -= un * n[a];
  const double ul = Len(u);
  for (double& x : u) x /= ul;
  const D3 v = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  const D3 q = Sub(p, m.center);
  const double dx = Dot(q, u), dy = Dot(q, v);
  const double e = std::sqrt((dx / m.semi_a) * (dx / m.semi_a) + (dy / m.semi_b) * (dy / m.semi_b));
  if (e >= 1.0) return {0, 0, 0};
  const double s = -std::cos(e * kPi / 2);
  return {s * (dx * u[0] + dy * v[0]), s * (dx * u[1] + dy * v[1]), s * (dx * u[2] + dy * v[2])};
}

inline D3 Reference(const MuscleSource& m, const Vec3f& p) {
  switch (m.kind) {
    case MuscleKind::kLinear:
      return RefLinear(m, p);
    case MuscleKind::kGeoface:
      return RefGeoface(m, p);
    case MuscleKind::kRadial:
      return RefRadial(m, p);
    case MuscleKind::kSphincter:
      return RefSphincter(m, p);
    default:
      return {0, 0, 0};
  }
}

// Group weight of vertex v for muscle m, from the source (JSON semantics).
inline double GroupWeight(const RigSource& rig, const MuscleSource& m, uint32_t v) {
  if (m.group.empty()) return 1.0;
  for (const auto& g : rig.groups)
    if (g.name == m.group) {
      for (const auto& mem : g.members)
        if (mem.first == v) return m.group_mode == GroupMode::kExclude ? 0.0 : mem.second;
      return m.group_mode == GroupMode::kExclude ? 1.0 : 0.0;
    }
  return 0.0;
}

}  // namespace myoface::test
