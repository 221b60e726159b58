#pragma once
// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320): the .myo checksum. Internal.
#include <cstddef>
#include <cstdint>

namespace myoface {

/// CRC-32 of `size` bytes at `data` (the zlib/PNG value: "123456789" -> 0xCBF43926).
uint32_t Crc32(const void* data, std::size_t size);

}  // namespace myoface
