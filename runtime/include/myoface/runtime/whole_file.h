#pragma once
// Whole files in and out, for the files a run reads once (rig, OBJ, config, calibration)
// and the files a command writes once (render -o, export-gltf -o, calibrate -o, preview
// PNGs, compile -o).
//
// Reading: the file is opened with O_NONBLOCK, so a FIFO without a writer or a device
// never blocks the open; it must be a regular file (fstat on the open descriptor, not the
// path, so a file swapped for a FIFO after a directory listing is caught too), and its
// size is checked against the caller's limit before a byte is read or allocated (a
// 600 MB sparse .myo, /dev/zero).
//
// Writing: the bytes go to a temporary file next to the destination, every write and the
// close are checked, then it is renamed over the destination: on a full disk the old file
// (or no file) is left, never a truncated one. A destination that exists and is not a
// regular file (a FIFO, /dev/null, /dev/full) is written in place, every write checked.
#include <cstddef>
#include <string>

#include "myoface/core/status.h"

namespace myoface {

/// Opens `path` for reading: non-blocking open, then regular files only (FIFOs too when
/// `allow_fifo`: a FIFO the user named on purpose), and no larger than `max_bytes`.
/// On success `*fd` is the descriptor in blocking mode and `*size` the file's size
/// (0 for a FIFO). kNotFound, kInvalidArgument (not a regular file), kOutOfMemory (too
/// large) or kIoError, each naming the path.
Status OpenInputFile(const std::string& path, bool allow_fifo, std::size_t max_bytes, int* fd,
                     std::size_t* size);

/// Reads a regular file of at most `max_bytes` whole into `out` (see OpenInputFile).
Status ReadWholeFile(const std::string& path, std::size_t max_bytes, std::string* out);

/// Writes `size` bytes to `path` whole or not at all (see above). kIoError naming the
/// path and the reason (e.g. "No space left on device").
Status WriteWholeFile(const std::string& path, const void* data, std::size_t size);

/// True when the two paths name the same existing file (same device and inode), e.g.
/// an output that would truncate an input. False when either does not exist.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace myoface
