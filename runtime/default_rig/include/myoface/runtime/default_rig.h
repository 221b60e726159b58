#pragma once
// The default rig compiled into the library: a .myo blob generated at build time from
// models/default/rig.json (or, until that exists, the small test rig models/test/rig.json),
// so the runtime works with no files at all. Load it with RigArenaBytes() + LoadRig().
#include <cstddef>
#include <cstdint>

namespace myoface {

/// The compiled default rig's bytes (64-byte aligned, static storage); `*size` receives
/// the byte count.
const uint8_t* DefaultRigBlob(std::size_t* size);

/// The rig JSON the blob was compiled from, relative to the source tree
/// ("models/test/rig.json"), for diagnostics.
const char* DefaultRigSourceName();

}  // namespace myoface
