#pragma once
// Which image formats ImageSource decodes, told from the file's first bytes, and whether
// the pixel data the header promises is really in the file.
//
// Debian's libstb (stb_image 2.27) decodes by content whatever the file is called, and
// tries ten formats. Some of them crash or hang on short input (a Softimage PIC with a
// short RLE packet reads through NULL; a Radiance HDR with a short RLE scanline loops for
// ever), and several return "success" for a truncated file with the missing part of the
// frame left as uninitialised heap (PGM/PPM, TGA, BMP, PSD, GIF). So a file is decoded
// only if its first bytes are one of the five formats we support, and, for the three
// whose readers do not notice a short file (PNM, BMP, TGA), only if the bytes the header
// implies are present. PNG (zlib and the row count are checked by stb) and JPEG (missing
// entropy-coded data reads as zero bits; scan coverage is checked in
// jpeg_huffman_check.h) need no length check here.
#include <cstddef>
#include <cstdint>

namespace myoface::platform {

/// The formats ImageSource accepts.
enum class ImageFormat { kUnknown, kPng, kJpeg, kPnm, kBmp, kTga };

/// The format the bytes are, by the same tests stb_image makes, in its order, restricted
/// to the five we accept: PNG signature; BMP "BM"; JPEG 0xFF (fill bytes) 0xD8; binary
/// PGM/PPM "P5"/"P6"; TGA (no magic) a header stb's TGA test accepts. A TGA header's
/// second byte is 0 or 1, which none of the other signatures stb tries can start with,
/// so stb takes the same decoder. Everything else (GIF, PSD, PIC, HDR, text) is kUnknown.
ImageFormat SniffImageFormat(const uint8_t* data, std::size_t size);

/// "PNG", "JPEG", ... for messages.
const char* ImageFormatName(ImageFormat format);

/// False (with a reason) if a PNM, BMP or TGA file is shorter than its header says: the
/// pixel rows, the palette, every RLE packet. True for the other formats.
bool PixelDataIsPresent(ImageFormat format, const uint8_t* data, std::size_t size,
                        const char** reason);

}  // namespace myoface::platform
