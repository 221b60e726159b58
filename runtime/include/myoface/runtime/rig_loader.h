#pragma once
// Loading a compiled .myo rig: RigArenaBytes sizes the arena before anything is copied;
// LoadRig checks the header, CRC32 and every count, offset, size, alignment and index,
// then copies the sections into the arena. Nothing else is allocated, and a corrupt blob
// is an error (kCorrupt / kParseError naming the section and value), never a crash.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"
#include "myoface/runtime/arena.h"
#include "myoface/runtime/rig.h"

namespace myoface {

/// The .myo format version this runtime reads and CompileRig writes.
constexpr uint32_t kMyoFormatVersion = 1;

/// Checks the header and section table of `blob` and reports in `*bytes` the arena
/// capacity LoadRig needs for it (including alignment padding and the Rig object).
Status RigArenaBytes(const void* blob, std::size_t size, std::size_t* bytes);

/// Validates `blob` fully and copies it into `arena`; `*out` points at the Rig (in the
/// arena) on success, null on failure. On failure the arena is left as it was.
Status LoadRig(const void* blob, std::size_t size, Arena* arena, const Rig** out);

}  // namespace myoface
