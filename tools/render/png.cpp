// png.cpp: the PNG container, the zlib wrapper, Adler-32 (png.h).
#include "tools/render/png.h"

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/io/crc32.h"
#include "tools/render/deflate.h"

namespace qloss {

uint32_t adler32_update(uint32_t adler, const void* bytes, size_t n) {
  // a = 1 + sum of bytes, b = sum of the running a's, both mod 65521. 5552 bytes is the longest
  // run whose sums cannot overflow 32 bits before the modulo (zlib's NMAX).
  constexpr uint32_t kMod = 65521;
  const auto* p = static_cast<const uint8_t*>(bytes);
  uint32_t a = adler & 0xFFFF, b = adler >> 16;
  while (n > 0) {
    const size_t run = n < 5552 ? n : 5552;
    for (size_t i = 0; i < run; ++i) {
      a += p[i];
      b += a;
    }
    a %= kMod;
    b %= kMod;
    p += run;
    n -= run;
  }
  return (b << 16) | a;
}

static void put_u32_be(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(char((v >> shift) & 0xFF));
}

// A chunk: length (of data), type, data, CRC-32 of type and data.
static void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32_be(out, uint32_t(data.size()));
  const size_t start = out.size();
  out.append(type, 4);
  out += data;
  put_u32_be(out, crc32_update(0, out.data() + start, out.size() - start));
}

// raw as a zlib stream (RFC 1950): header 0x78 0x01 (deflate with a 32 KiB window, no
// dictionary; 0x7801 is a multiple of 31 as required), the deflate data, Adler-32 of raw.
static std::string zlib_stream(const std::string& raw) {
  std::string out = "\x78\x01" + deflate_fixed(raw);
  put_u32_be(out, adler32_update(1, raw.data(), raw.size()));
  return out;
}

std::string encode_png(const Image& image) {
  QLOSS_CHECK(image.width >= 1 && image.height >= 1 &&
                  image.rgb.size() == size_t(image.width) * size_t(image.height) * 3,
              "encode_png: expected ", image.width, " * ", image.height, " * 3 bytes of pixels, got ",
              image.rgb.size());
  std::string out = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put_u32_be(ihdr, uint32_t(image.width));
  put_u32_be(ihdr, uint32_t(image.height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // bit depth, colour type, compression, filter, interlace
  put_chunk(out, "IHDR", ihdr);

  const size_t row = size_t(image.width) * 3;
  std::string raw;
  raw.reserve(size_t(image.height) * (row + 1));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');  // filter type 0: the row as is
    raw.append(reinterpret_cast<const char*>(image.rgb.data()) + size_t(y) * row, row);
  }
  put_chunk(out, "IDAT", zlib_stream(raw));
  put_chunk(out, "IEND", "");
  return out;
}

void write_png(const std::string& path, const Image& image) { write_file_atomically(path, encode_png(image)); }

}  // namespace qloss
