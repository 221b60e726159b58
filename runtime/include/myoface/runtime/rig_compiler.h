#pragma once
// CompileRig: RigSource -> compiled .myo blob (host side; it uses std::vector). It
// validates the source, evaluates every muscle kernel on the neutral mesh to build the
// influence tables, and lays the sections out as docs/model-format.md describes.
#include <cstdint>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface {

/// Compiles `rig` into `out` (replaced). Fails with ValidateRigSource()'s message when
/// the source is invalid; `out` is then empty.
Status CompileRig(const RigSource& rig, std::vector<uint8_t>* out);

}  // namespace myoface
