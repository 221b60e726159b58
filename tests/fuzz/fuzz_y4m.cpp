// Fuzz target: YUV4MPEG2 input. The whole input is parsed as a header line by
// ParseY4mHeader and, as a file, read frame by frame through Y4mSource (with small
// maximum dimensions so one run stays cheap).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "fuzz_input_file.h"
#include "myoface/platform/input/y4m_header.h"
#include "myoface/platform/input/y4m_source.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  // The header parser on the first line (with and without its newline).
  const void* nl = std::memchr(data, '\n', size);
  const std::size_t line =
      nl ? static_cast<std::size_t>(static_cast<const uint8_t*>(nl) - data) + 1 : size;
  myoface::platform::Y4mHeader header;
  (void)myoface::platform::ParseY4mHeader(reinterpret_cast<const char*>(data), line, "fuzz",
                                          &header);

  const std::string path = myoface::fuzz::WriteInputFile("input.y4m", data, size);
  myoface::platform::Y4mSourceOptions options;
  options.max_width = 256;
  options.max_height = 256;
  myoface::platform::Y4mSource source(path, options);
  if (!source.Open().ok()) return 0;
  myoface::GrayView view;
  myoface::Status why;
  for (std::size_t frames = 0;; ++frames) {
    if (frames > size + 1) std::abort();  // every frame consumes input: must end
    const myoface::FrameResult r = source.Next(&view, &why);
    if (r == myoface::FrameResult::kFrame) {
      if (view.width != source.header().width || view.height != source.header().height)
        std::abort();
      // Read every pixel of the view: ASan checks the buffer really holds them.
      volatile unsigned sum = 0;
      for (int y = 0; y < view.height; ++y) {
        for (int x = 0; x < view.width; ++x) sum = sum + view.data[y * view.stride_bytes + x];
      }
    } else if (r != myoface::FrameResult::kSkipped) {
      break;
    }
  }
  source.Close();
  return 0;
}
