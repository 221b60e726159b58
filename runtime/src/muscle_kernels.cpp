#include "myoface/runtime/muscle_kernels.h"

#include <cmath>

#include "myoface/core/math_constants.h"
#include "myoface/core/rotation.h"

namespace myoface {
namespace {

inline float Dot(const float a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline void Sub(const float a[3], const float b[3], float o[3]) {
  o[0] = a[0] - b[0];
  o[1] = a[1] - b[1];
  o[2] = a[2] - b[2];
}
inline void Cross(const float a[3], const float b[3], float o[3]) {
  const float x = a[1] * b[2] - a[2] * b[1];
  const float y = a[2] * b[0] - a[0] * b[2];
  const float z = a[0] * b[1] - a[1] * b[0];
  o[0] = x;
  o[1] = y;
  o[2] = z;
}
inline void Zero(float d[3]) { d[0] = d[1] = d[2] = 0.0f; }

}  // namespace

namespace {
bool Finite3(const float v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
float Norm3(const float v[3]) { return std::sqrt(Dot(v, v)); }

Status CheckVec(const float v[3], const char* field) {
  if (!Finite3(v))
    return Status::Error(StatusCode::kInvalidArgument, "%s = (%g, %g, %g) is not finite", field,
                         v[0], v[1], v[2]);
  return Status::Ok();
}

}  // namespace

Status CheckMuscleParams(const MuscleParams& m, float range_lo, float range_hi,
                         GroupMode group_mode, bool has_group) {
  if (static_cast<uint32_t>(m.kind) > static_cast<uint32_t>(MuscleKind::kRotation))
    return Status::Error(StatusCode::kInvalidArgument, "kind = %u is not a known kind",
                         static_cast<unsigned>(m.kind));
  if (!std::isfinite(range_lo) || !std::isfinite(range_hi) || !(range_lo < range_hi))
    return Status::Error(StatusCode::kInvalidArgument,
                         "range = [%g, %g] must be finite with lo < hi", range_lo, range_hi);
  if (static_cast<uint32_t>(group_mode) > static_cast<uint32_t>(GroupMode::kExclude))
    return Status::Error(StatusCode::kInvalidArgument, "group_mode = %u is not a known mode",
                         static_cast<unsigned>(group_mode));
  switch (m.kind) {
    case MuscleKind::kLinear:
    case MuscleKind::kGeoface:
    case MuscleKind::kRadial: {
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.attachment, "attachment"));
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.insertion, "insertion"));
      float d[3];
      Sub(m.insertion, m.attachment, d);
      if (!(Norm3(d) > 0.0f))
        return Status::Error(StatusCode::kInvalidArgument,
                             "zero length (attachment == insertion = (%g, %g, %g))",
                             m.attachment[0], m.attachment[1], m.attachment[2]);
      if (m.kind == MuscleKind::kRadial) {
        if (!std::isfinite(m.radius) || !(m.radius > 0.0f))
          return Status::Error(StatusCode::kInvalidArgument, "radius = %g must be finite and > 0",
                               m.radius);
        break;
      }
      // geoface divides by cos(Omega), so its zone must stay below 90 degrees.
      const bool geoface = m.kind == MuscleKind::kGeoface;
      const float zone_max = geoface ? 90.0f : 180.0f;
      if (!std::isfinite(m.zone_deg) || !(m.zone_deg > 0.0f) ||
          (geoface ? !(m.zone_deg < zone_max) : !(m.zone_deg <= zone_max)))
        return Status::Error(StatusCode::kInvalidArgument, "zone_deg = %g must lie in (0, %g%c",
                             m.zone_deg, zone_max, geoface ? ')' : ']');
      if (!std::isfinite(m.fall_start) || m.fall_start < 0.0f)
        return Status::Error(StatusCode::kInvalidArgument,
                             "fall_start = %g must be finite and >= 0", m.fall_start);
      if (!std::isfinite(m.fall_end) || !(m.fall_end > m.fall_start))
        return Status::Error(StatusCode::kInvalidArgument,
                             "fall_end = %g must be finite and > fall_start = %g", m.fall_end,
                             m.fall_start);
      break;
    }
    case MuscleKind::kSphincter: {
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.center, "center"));
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.axis_x, "axis_x"));
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.normal, "normal"));
      const float nn = Norm3(m.normal);
      if (!(nn > 0.0f)) return Status::Error(StatusCode::kInvalidArgument, "normal = (0, 0, 0)");
      const float an = Dot(m.axis_x, m.normal) / nn;
      const float u[3] = {m.axis_x[0] - an * m.normal[0] / nn, m.axis_x[1] - an * m.normal[1] / nn,
                          m.axis_x[2] - an * m.normal[2] / nn};
      if (!(Norm3(u) > 1e-6f * (Norm3(m.axis_x) + 1e-30f)) || !(Norm3(m.axis_x) > 0.0f))
        return Status::Error(StatusCode::kInvalidArgument,
                             "axis_x = (%g, %g, %g) is zero or parallel to the normal", m.axis_x[0],
                             m.axis_x[1], m.axis_x[2]);
      if (!std::isfinite(m.semi_a) || !std::isfinite(m.semi_b) || !(m.semi_a > 0.0f) ||
          !(m.semi_b > 0.0f))
        return Status::Error(StatusCode::kInvalidArgument,
                             "semi_axes = [%g, %g] must be finite and > 0", m.semi_a, m.semi_b);
      break;
    }
    case MuscleKind::kRotation: {
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.pivot, "pivot"));
      MYOFACE_RETURN_IF_ERROR(CheckVec(m.axis, "axis"));
      if (!(Norm3(m.axis) > 0.0f))
        return Status::Error(StatusCode::kInvalidArgument, "axis = (0, 0, 0)");
      if (!std::isfinite(m.degrees_per_unit) || m.degrees_per_unit == 0.0f)
        return Status::Error(StatusCode::kInvalidArgument,
                             "degrees_per_unit = %g must be finite and non-zero",
                             m.degrees_per_unit);
      if (!has_group)
        return Status::Error(StatusCode::kInvalidArgument,
                             "a rotation needs a group (its vertex weights)");
      if (group_mode == GroupMode::kExclude)
        return Status::Error(StatusCode::kInvalidArgument,
                             "a rotation's group must have group_mode weight, not exclude");
      break;
    }
  }
  return Status::Ok();
}

void LinearMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]) {
  Zero(d);
  float v[3], mv[3];
  Sub(p, m.attachment, v);
  Sub(m.insertion, m.attachment, mv);
  const float dist = std::sqrt(Dot(v, v));
  const float mlen = std::sqrt(Dot(mv, mv));
  // At the attachment the direction towards it is undefined; the formula's r is 0 there.
  if (!(dist > 0.0f) || !(mlen > 0.0f) || dist > m.fall_end) return;
  const float cos_mu = Dot(v, mv) / (dist * mlen);
  if (cos_mu < std::cos(m.zone_deg * kDegToRadF)) return;  // mu > Omega: outside the zone
  float r;
  if (dist < m.fall_start) {
    r = std::cos((1.0f - dist / m.fall_start) * kHalfPiF);
  } else {
    r = std::cos((dist - m.fall_start) / (m.fall_end - m.fall_start) * kHalfPiF);
  }
  const float s = -cos_mu * r / dist;  // (V1 - P)/|V1 - P| = -v/dist
  d[0] = s * v[0];
  d[1] = s * v[1];
  d[2] = s * v[2];
}

void RadialMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]) {
  Zero(d);
  float r[3];
  Sub(p, m.attachment, r);
  const float len = std::sqrt(Dot(r, r));
  if (!(len <= m.radius) || !(m.radius > 0.0f)) return;
  const float b = std::cos(kHalfPiF * len / m.radius);
  d[0] = b * (m.insertion[0] - m.attachment[0]);
  d[1] = b * (m.insertion[1] - m.attachment[1]);
  d[2] = b * (m.insertion[2] - m.attachment[2]);
}

void GeofaceMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]) {
  Zero(d);
  float v[3], mv[3];
  Sub(p, m.attachment, v);
  Sub(m.insertion, m.attachment, mv);
  const float dist = std::sqrt(Dot(v, v));
  const float mlen = std::sqrt(Dot(mv, mv));
  if (!(dist > 0.0f) || !(mlen > 0.0f) || dist > m.fall_end) return;
  const float cos_mu = Dot(v, mv) / (dist * mlen);
  const float cos_zone = std::cos(m.zone_deg * kDegToRadF);
  if (cos_mu < cos_zone) return;
  float r = 1.0f;
  if (dist >= m.fall_start) {
    r = std::cos(kHalfPiF * (dist - m.fall_start) / (m.fall_end - m.fall_start));
  }
  const float s = -(cos_mu / cos_zone - 1.0f) * r;  // times (A - P) = -v
  d[0] = s * v[0];
  d[1] = s * v[1];
  d[2] = s * v[2];
}

void SphincterMuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]) {
  Zero(d);
  // In-plane frame: u = axis_x made perpendicular to the normal, v = n x u.
  const float nlen = std::sqrt(Dot(m.normal, m.normal));
  if (!(nlen > 0.0f) || !(m.semi_a > 0.0f) || !(m.semi_b > 0.0f)) return;
  const float n[3] = {m.normal[0] / nlen, m.normal[1] / nlen, m.normal[2] / nlen};
  const float an = Dot(m.axis_x, n);
  float u[3] = {m.axis_x[0] - an * n[0], m.axis_x[1] - an * n[1], m.axis_x[2] - an * n[2]};
  const float ulen = std::sqrt(Dot(u, u));
  if (!(ulen > 0.0f)) return;
  u[0] /= ulen;
  u[1] /= ulen;
  u[2] /= ulen;
  float v[3];
  Cross(n, u, v);
  float q[3];
  Sub(p, m.center, q);
  const float dx = Dot(q, u), dy = Dot(q, v);
  const float ex = dx / m.semi_a, ey = dy / m.semi_b;
  const float e = std::sqrt(ex * ex + ey * ey);
  if (!(e < 1.0f)) return;
  const float s = -std::cos(e * kHalfPiF);
  for (int a = 0; a < 3; ++a) d[a] = s * (dx * u[a] + dy * v[a]);
}

void MuscleDisplacement(const MuscleParams& m, const float p[3], float d[3]) {
  switch (m.kind) {
    case MuscleKind::kLinear:
      LinearMuscleDisplacement(m, p, d);
      return;
    case MuscleKind::kRadial:
      RadialMuscleDisplacement(m, p, d);
      return;
    case MuscleKind::kGeoface:
      GeofaceMuscleDisplacement(m, p, d);
      return;
    case MuscleKind::kSphincter:
      SphincterMuscleDisplacement(m, p, d);
      return;
    case MuscleKind::kRotation:
      break;
  }
  Zero(d);
}

void RotatePoint(const float pivot[3], const float axis_unit[3], float angle_rad, const float p[3],
                 float out[3]) {
  // The matrix the deformer and the solver binding rotate by (core/rotation.h), applied
  // as the binding applies it, so this reference form cannot drift from them.
  float r[9];
  RotationMatrix(axis_unit, angle_rad, r);
  RotateAboutPivot(r, pivot, p, out);
}

}  // namespace myoface
