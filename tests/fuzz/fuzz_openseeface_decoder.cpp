// Fuzz target: the OpenSeeFace binary packet decoder. Accepted packets must have a face
// count within the limit and only finite numbers (the decoder promises both).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "myoface/platform/sinks/openseeface_packet.h"

namespace {

void CheckFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace myoface::sinks;
  std::unique_ptr<uint8_t[]> copy(new uint8_t[size == 0 ? 1 : size]);
  if (size > 0) std::memcpy(copy.get(), data, size);
  // Fewer slots than the protocol maximum, to exercise the "too many faces" path too.
  constexpr int kSlots = 3;
  auto faces = std::make_unique<OpenSeeFaceFace[]>(kSlots);
  int num = -1;
  if (!DecodeOpenSeeFace(copy.get(), size, faces.get(), kSlots, &num).ok()) return 0;
  if (num < 1 || num > kSlots) std::abort();
  if (size != static_cast<std::size_t>(num) * kOpenSeeFaceFaceBytes) std::abort();
  for (int f = 0; f < num; ++f) {
    const OpenSeeFaceFace& face = faces[f];
    if (!std::isfinite(face.time) || face.success > 1) std::abort();
    CheckFinite(&face.width, 1);
    CheckFinite(&face.height, 1);
    CheckFinite(&face.pnp_error, 1);
    CheckFinite(face.quaternion_xyzw, 4);
    CheckFinite(face.euler_deg, 3);
    CheckFinite(face.translation, 3);
    CheckFinite(face.confidence, kOpenSeeFaceLandmarks);
    CheckFinite(face.landmark_x, kOpenSeeFaceLandmarks);
    CheckFinite(face.landmark_y, kOpenSeeFaceLandmarks);
    CheckFinite(&face.points3d_wire[0][0], kOpenSeeFacePoints3d * 3);
    CheckFinite(face.features, kOpenSeeFaceFeatures);
    // Round trip: what was accepted re-encodes to the same bytes.
    uint8_t again[kOpenSeeFaceFaceBytes];
    WriteOpenSeeFaceFace(face, again);
    if (std::memcmp(again, data + f * kOpenSeeFaceFaceBytes, kOpenSeeFaceFaceBytes) != 0)
      std::abort();
  }
  return 0;
}
