// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as used by every GIV chunk.
#ifndef GIV_CRC32C_H
#define GIV_CRC32C_H

#include <cstddef>
#include <cstdint>

namespace giv::dec {

// Continues a CRC: crc32c_update(crc32c_update(0, a), b) == CRC-32C of a || b. Start with 0.
uint32_t crc32c_update(uint32_t crc, const uint8_t* data, size_t size);

inline uint32_t crc32c(const uint8_t* data, size_t size) {
  return crc32c_update(0, data, size);
}

}  // namespace giv::dec

#endif  // GIV_CRC32C_H
