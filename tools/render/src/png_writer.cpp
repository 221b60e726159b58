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
#include <vector>

#include "myoface/render/rasterizer.h"
#include "myoface/runtime/whole_file.h"

namespace myoface::render {
namespace {

// stbi_write_png() ignores short writes and fclose errors (a full disk left a truncated
// PNG and "wrote ..."): the PNG is encoded to memory and written with WriteWholeFile.
void AppendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  const auto* bytes = static_cast<const unsigned char*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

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
    if (!stbi_write_png_to_func(&Sink::Write, &sink, image.width, image.height, 3, image.rgb.data(),
                                image.width * 3) ||
        !sink.ok || std::fflush(stdout) != 0) {
      return Status::Error(StatusCode::kIoError, "png: cannot write to standard output");
    }
    return Status::Ok();
  }
  std::vector<unsigned char> png;
  if (!stbi_write_png_to_func(AppendBytes, &png, image.width, image.height, 3, image.rgb.data(),
                              image.width * 3)) {
    return Status::Error(StatusCode::kInternal, "png: cannot encode %s", path.c_str());
  }
  Status st = WriteWholeFile(path, png.data(), png.size());
  if (!st.ok()) return Status::Error(st.code(), "png: %s", st.message());
  return Status::Ok();
}

}  // namespace myoface::render
