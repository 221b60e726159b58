#pragma once
// A guard in front of stb_image's PNG reader: Debian 12's stb_image (2.27) grows its IDAT
// buffer to the length a chunk header declares before reading the chunk, so a 100-byte
// PNG declaring a 1.5 GB IDAT makes it allocate 1.5 GB (found by fuzz_image_source with
// -malloc_limit_mb=512). A chunk cannot be longer than what is left of the file, so this
// walks the chunk headers against the file size and rejects such files before stb
// allocates; anything that is not a PNG passes through untouched.

#include <cstddef>
#include <cstdint>

namespace myoface::platform {

/// False (with a reason) if the file bytes are a PNG with a chunk whose declared length
/// runs past the end of the file; true otherwise (including non-PNG data).
bool PngChunksFitTheFile(const uint8_t* data, std::size_t size, const char** reason);

}  // namespace myoface::platform
