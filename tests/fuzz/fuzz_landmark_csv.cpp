// Fuzz target: the landmark CSV reader (header, then every row until the end; malformed
// rows are skipped and reading goes on, exactly as the run loop uses it).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_input_file.h"
#include "myoface/core/limits.h"
#include "myoface/platform/input/landmark_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = myoface::fuzz::WriteInputFile("input.csv", data, size);
  myoface::platform::LandmarkCsvSource source(path);
  if (!source.Open().ok()) return 0;
  if (source.point_count() < 1 || source.point_count() > myoface::kMaxLandmarks) std::abort();
  myoface::Landmarks lm;
  myoface::Status why;
  // Each call consumes one line and the input is finite, so this ends; the bound is a
  // guard against a reader that stops advancing (which would be a bug: abort).
  for (std::size_t rows = 0;; ++rows) {
    if (rows > size + 1) std::abort();
    const myoface::FrameResult r = source.Next(&lm, &why);
    if (r == myoface::FrameResult::kEnd || r == myoface::FrameResult::kFatal) break;
    if (r == myoface::FrameResult::kFrame && lm.count != source.point_count()) std::abort();
  }
  source.Close();
  return 0;
}
