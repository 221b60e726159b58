#pragma once
// ValidateRigSource: the full semantic check of a rig in source form, shared by the JSON
// loader, the Parke–Waters importer and the compiler, so every path into a .myo rejects
// the same mistakes with the same message.
#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface {

/// Checks counts against limits.h and the format limits in rig.h, indices in range,
/// finite numbers, per-kind parameters (zero-length muscles, fall_end > fall_start,
/// zone angles, radii, semi-axes, rotation axis and group), group and mirror names,
/// duplicate names, triangles with repeated indices or the same vertices as another
/// triangle, feature points and expressions
/// (unknown muscle names, values outside the muscle's range). Returns kInvalidArgument
/// naming the item (muscle/feature point/expression name or index), field and value.
Status ValidateRigSource(const RigSource& rig);

}  // namespace myoface
