#pragma once
// Fuzz helper for parsers that take a path: the input bytes are written to a file in a
// per-process directory on tmpfs (/dev/shm when present, else $TMPDIR or /tmp) and the
// same file name is reused for every run, so a long fuzzing session creates no garbage.
#include <cstddef>
#include <cstdint>
#include <string>

namespace myoface::fuzz {

/// Directory private to this fuzzer process (created on first use, removed at exit).
const std::string& ScratchDir();

/// Writes `size` bytes to ScratchDir()/`name` (replacing it) and returns the full path.
/// Aborts on a write error: a fuzzer that cannot write its input must not report success.
std::string WriteInputFile(const char* name, const uint8_t* data, std::size_t size);

}  // namespace myoface::fuzz
