#pragma once
// A guard in front of stb_image's PGM/PPM reader: Debian 12's stb_image (2.27) reads the
// header's width, height and maximum value into an int digit by digit without a bound,
// so "P5 1 12000000000..." is a signed integer overflow (undefined behaviour, found by
// fuzz_image_source under UBSan) whose wrapped result becomes the image size; and it
// converts a 16-bit PPM to gray with its 8-bit routine, overflowing a heap buffer on the
// read-back (ASan). This reads the header the way stb does and rejects numbers above
// INT_MAX and 16-bit PPMs before stb sees them; anything that is not a binary PGM/PPM
// passes through untouched.

#include <cstddef>
#include <cstdint>

namespace myoface::platform {

/// False (with a reason) if the file bytes are a P5/P6 whose header holds a number
/// stb_image would overflow on, or a 16-bit P6; true otherwise (including other formats).
bool PnmHeaderIsSafe(const uint8_t* data, std::size_t size, const char** reason);

}  // namespace myoface::platform
