#include "myoface/runtime/rig_source.h"

namespace myoface {
namespace {

void Copy3(const Vec3f& s, float d[3]) {
  d[0] = s[0];
  d[1] = s[1];
  d[2] = s[2];
}

}  // namespace

MuscleParams MuscleParamsFrom(const MuscleSource& m) {
  MuscleParams p;
  p.kind = m.kind;
  Copy3(m.attachment, p.attachment);
  Copy3(m.insertion, p.insertion);
  p.zone_deg = m.zone_deg;
  p.fall_start = m.fall_start;
  p.fall_end = m.fall_end;
  p.radius = m.radius;
  Copy3(m.center, p.center);
  Copy3(m.axis_x, p.axis_x);
  Copy3(m.normal, p.normal);
  p.semi_a = m.semi_a;
  p.semi_b = m.semi_b;
  Copy3(m.pivot, p.pivot);
  Copy3(m.axis, p.axis);
  p.degrees_per_unit = m.degrees_per_unit;
  return p;
}

}  // namespace myoface
