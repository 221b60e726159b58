// Fuzz target: the `myoface` OSC schema decoder (`myoface receive --protocol myoface`).
// The input is split into datagrams at the 4-byte marker FF FE FD FC (absent: one
// datagram), all fed to one decoder, because it keeps names across datagrams. Every
// accepted datagram must respect the decoder's promises: counts within limits.h and no
// NaN/Inf anywhere.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "myoface/core/limits.h"
#include "myoface/platform/sinks/myoface_decoder.h"

namespace {

void CheckFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) std::abort();
  }
}

void CheckDatagram(const myoface::sinks::MyofaceDatagram& d) {
  if (!std::isfinite(d.time_s)) std::abort();
  if (d.has_state) {
    if (d.num_muscles < 0 || d.num_muscles > myoface::kMaxMuscles) std::abort();
    if (d.num_expressions < 0 || d.num_expressions > myoface::kMaxExpressions) std::abort();
    if (d.num_action_units < 0 || d.num_action_units > myoface::kMaxActionUnits) std::abort();
    CheckFinite(d.pose, myoface::sinks::schema::kPoseFloats);
    CheckFinite(d.muscles, d.num_muscles);
    CheckFinite(d.expression_weights, d.num_expressions);
    CheckFinite(d.au_intensity, d.num_action_units);
    CheckFinite(d.eyes_jaw, 3);
    CheckFinite(d.arkit, myoface::sinks::schema::kArkitFloats);
    if (!std::isfinite(d.top_confidence)) std::abort();
    if (std::memchr(d.top_label, '\0', sizeof(d.top_label)) == nullptr) std::abort();
  }
  if (d.has_landmarks) {
    if (d.landmark_n < 0 || d.landmark_first < 0 || d.landmark_total > myoface::kMaxLandmarks ||
        d.landmark_first + d.landmark_n > d.landmark_total) {
      std::abort();
    }
    CheckFinite(d.landmark_x + d.landmark_first, d.landmark_n);
    CheckFinite(d.landmark_y + d.landmark_first, d.landmark_n);
    CheckFinite(d.landmark_conf + d.landmark_first, d.landmark_n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static const uint8_t kMarker[4] = {0xFF, 0xFE, 0xFD, 0xFC};
  myoface::sinks::MyofaceDecoder decoder;
  auto datagram = std::make_unique<myoface::sinks::MyofaceDatagram>();
  std::size_t begin = 0;
  while (begin <= size) {
    std::size_t end = begin;
    while (end + 4 <= size && std::memcmp(data + end, kMarker, 4) != 0) ++end;
    if (end + 4 > size) end = size;
    // Copy into an exact-size heap block so ASan sees any read past the datagram.
    const std::size_t n = end - begin;
    std::unique_ptr<uint8_t[]> copy(new uint8_t[n == 0 ? 1 : n]);
    if (n > 0) std::memcpy(copy.get(), data + begin, n);
    *datagram = myoface::sinks::MyofaceDatagram();
    if (decoder.Decode(copy.get(), n, datagram.get()).ok()) CheckDatagram(*datagram);
    begin = end + 4;
  }
  // The name tables stay consistent whatever arrived.
  if (decoder.num_muscle_names() < 0 || decoder.num_muscle_names() > myoface::kMaxMuscles)
    std::abort();
  if (decoder.num_expression_names() < 0 ||
      decoder.num_expression_names() > myoface::kMaxExpressions)
    std::abort();
  for (int i = 0; i < decoder.num_muscle_names(); ++i) {
    if (std::memchr(decoder.muscle_name(i), '\0', myoface::kMaxNameBytes) == nullptr) std::abort();
  }
  for (int i = 0; i < decoder.num_expression_names(); ++i) {
    if (std::memchr(decoder.expression_name(i), '\0', myoface::kMaxNameBytes) == nullptr)
      std::abort();
  }
  (void)decoder.names_complete();
  return 0;
}
