// crc32.cpp: CRC-32/IEEE, table-driven.
#include "core/io/crc32.h"

#include <array>

namespace qloss {

// Table-driven CRC-32 with the reflected IEEE polynomial 0xEDB88320 (as in zlib's crc32).
uint32_t crc32_update(uint32_t crc, const void* bytes, size_t n) {
  static constexpr std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(bytes);
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

}  // namespace qloss
