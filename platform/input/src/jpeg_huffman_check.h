#pragma once
// A guard in front of stb_image for one known bug: Debian 12's stb_image (2.27, also in
// the shared libstb) overflows a heap buffer when a JPEG's DHT segment declares more than
// 256 Huffman codes (upstream 2.28 rejects such files with "bad DHT header"). Found by
// fuzz_image_source. This walks the JPEG's marker segments and rejects those files before
// stb sees them; anything that is not a JPEG passes through untouched. The same walk
// rejects JPEGs with a component no scan decodes (2.27 leaves its buffer uninitialised).
#include <cstddef>
#include <cstdint>

namespace myoface::platform {

/// False (with a reason) if the file bytes are a JPEG with a Huffman table stb_image would
/// overflow on or read uninitialised, or a frame component no scan decodes; true otherwise
/// (including non-JPEG data, which the decoder then judges).
bool JpegHuffmanTablesAreSafe(const uint8_t* data, std::size_t size, const char** reason);

}  // namespace myoface::platform
