// Fuzz target: still images through ImageSource (stb_image behind our size limit). The
// input is written as a .png file; stb_image detects the real format from the content, so
// the corpus holds PNG, JPEG, BMP, PGM and TGA files alike. The limit is small (256x256)
// to keep runs cheap and to exercise the "larger than the maximum" path.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_input_file.h"
#include "myoface/platform/input/image_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = myoface::fuzz::WriteInputFile("input.png", data, size);
  myoface::platform::ImageSourceOptions options;
  options.max_width = 256;
  options.max_height = 256;
  myoface::platform::ImageSource source(path, options);
  // Each broken promise says which one before aborting: a bare abort() in a long run is
  // hard to tell apart from the others by its line number alone.
  const myoface::Status opened = source.Open();
  if (!opened.ok()) {  // the file exists: Open cannot fail
    std::fprintf(stderr, "fuzz_image_source: Open failed: %s\n", opened.message());
    std::abort();
  }
  myoface::GrayView view;
  myoface::Status why;
  const myoface::FrameResult r = source.Next(&view, &why);
  if (r == myoface::FrameResult::kFrame) {
    if (view.width < 1 || view.height < 1 || view.width > 256 || view.height > 256) {
      std::fprintf(stderr, "fuzz_image_source: frame of %dx%d outside 1x1..256x256\n", view.width,
                   view.height);
      std::abort();
    }
    volatile unsigned sum = 0;
    for (int y = 0; y < view.height; ++y) {
      for (int x = 0; x < view.width; ++x) sum = sum + view.data[y * view.stride_bytes + x];
    }
  }
  source.Close();
  return 0;
}
