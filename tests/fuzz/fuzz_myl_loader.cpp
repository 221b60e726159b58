// Fuzz target: the compact landmark model loader (.myl). The input's CRC field is
// rewritten to the CRC of its bytes first, so mutations reach the structural and value
// checks behind the CRC (otherwise nearly every mutation stops there). A model that binds
// must then be safe to run: the predictor evaluates it on a small image with a box partly
// outside it, letting ASan catch any index the loader accepted but should not have.
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "myoface/platform/input/shape_model.h"

namespace {
// Keeps one iteration small (the loader itself accepts up to its limits).
constexpr std::size_t kMaxFuzzBytes = 1u << 20;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size > kMaxFuzzBytes) return 0;
  // A 16-byte aligned copy, as the loader reads files into its arena.
  void* blob = std::aligned_alloc(16, (size + 15) / 16 * 16 + 16);
  if (size) std::memcpy(blob, data, size);
  auto* bytes = static_cast<unsigned char*>(blob);
  if (size >= 16) {
    const uint32_t crc = static_cast<uint32_t>(
        crc32(crc32(0L, Z_NULL, 0), bytes + 16, static_cast<uInt>(size - 16)));
    std::memcpy(bytes + 12, &crc, 4);
  }
  myoface::platform::ShapeModel model;
  if (myoface::platform::BindShapeModel(blob, size, &model).ok()) {
    const std::size_t scratch = myoface::platform::ShapePredictor::ScratchBytes(
                                    model.num_points, model.features_per_level) +
                                16;
    std::vector<unsigned char> arena_buffer(scratch);
    myoface::Arena arena(arena_buffer.data(), arena_buffer.size());
    myoface::platform::ShapePredictor predictor;
    if (predictor.Init(&model, &arena).ok()) {
      std::vector<uint8_t> pixels(32 * 24);
      for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 7);
      myoface::GrayView image;
      image.data = pixels.data();
      image.width = 32;
      image.height = 24;
      image.stride_bytes = 32;
      std::vector<float> x(static_cast<std::size_t>(model.num_points)), y(x.size());
      predictor.Predict(image, -8, 4, 30, 40, x.data(), y.data());
    }
  }
  std::free(blob);
  return 0;
}
