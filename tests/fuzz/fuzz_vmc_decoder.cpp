// Fuzz target: the VMC (OSC) decoder. One datagram per input, copied into an exact-size
// heap block so ASan sees any read past its end; accepted datagrams must be finite and
// within the blend value limit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "myoface/platform/sinks/vmc_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  std::unique_ptr<uint8_t[]> copy(new uint8_t[size == 0 ? 1 : size]);
  if (size > 0) std::memcpy(copy.get(), data, size);
  auto d = std::make_unique<myoface::sinks::VmcDatagram>();
  if (!myoface::sinks::DecodeVmc(copy.get(), size, d.get()).ok()) return 0;
  if (d->num_blend < 0 || d->num_blend > myoface::sinks::kMaxVmcBlendValues) std::abort();
  if (d->num_ok_args < 0 || d->num_ok_args > 4) std::abort();
  if (!std::isfinite(d->time_s)) std::abort();
  for (float v : d->head_position)
    if (!std::isfinite(v)) std::abort();
  for (float v : d->head_quat_xyzw)
    if (!std::isfinite(v)) std::abort();
  for (int i = 0; i < d->num_blend; ++i) {
    if (!std::isfinite(d->blend_value[i])) std::abort();
    if (std::memchr(d->blend_name[i], '\0', myoface::kMaxNameBytes) == nullptr) std::abort();
    (void)d->Blend(d->blend_name[i]);
  }
  return 0;
}
