// crc32.h: the CRC-32/IEEE checksum (reflected polynomial 0xEDB88320: the zlib, PNG and gzip
// one). Safetensors files written by qloss carry it over header and data (safetensors.h); every
// PNG chunk ends with it (tools/render/png.cpp).
#pragma once
#include <cstddef>
#include <cstdint>

namespace qloss {

// CRC-32 of n bytes, continuing from crc (0 to start): crc32_update(crc32_update(0, a), b) is the
// CRC of a followed by b.
uint32_t crc32_update(uint32_t crc, const void* bytes, size_t n);

}  // namespace qloss
