// Fuzz target: the iBUG .pts landmark reader (ReadPts takes a path: the input goes
// through a scratch file on tmpfs).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_input_file.h"
#include "myoface/core/limits.h"
#include "myoface/platform/input/landmark_pts.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = myoface::fuzz::WriteInputFile("input.pts", data, size);
  myoface::Landmarks lm;
  if (myoface::platform::ReadPts(path.c_str(), &lm).ok()) {
    // A successful read promises a count within the fixed capacity.
    if (lm.count < 1 || lm.count > myoface::kMaxLandmarks) std::abort();
  }
  return 0;
}
