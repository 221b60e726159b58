// PNG output through stb_image_write (Debian libstb-dev). The implementation is compiled
// here with static linkage so it cannot clash with another copy elsewhere in a binary.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <cstdio>

#include "myoface/render/rasterizer.h"

namespace myoface::render {

Status WritePng(const RgbImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
    return Status::Error(StatusCode::kInvalidArgument, "png: image %dx%d has %zu bytes",
                         image.width, image.height, image.rgb.size());
  }
  // "-" is standard output, as everywhere on the command line (render -o -).
  if (path == "-") {
    struct Sink {
      bool ok = true;
      static void Write(void* ctx, void* data, int size) {
        auto* sink = static_cast<Sink*>(ctx);
        const std::size_t n = static_cast<std::size_t>(size);
        if (sink->ok && std::fwrite(data, 1, n, stdout) != n) sink->ok = false;
      }
    } sink;
    if (!stbi_write_png_to_func(&Sink::Write, &sink, image.width, image.height, 3,
                                image.rgb.data(), image.width * 3) ||
        !sink.ok || std::fflush(stdout) != 0) {
      return Status::Error(StatusCode::kIoError, "png: cannot write to standard output");
    }
    return Status::Ok();
  }
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, image.rgb.data(),
                      image.width * 3)) {
    return Status::Error(StatusCode::kIoError, "png: cannot write %s", path.c_str());
  }
  return Status::Ok();
}

}  // namespace myoface::render
