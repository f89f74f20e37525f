// png.h: write an Image (image.h) as a PNG file, with no library.
//
// The file follows the PNG specification (W3C, 2nd edition, 2003): the 8-byte signature, an IHDR
// chunk (width, height, bit depth 8, colour type 2 = RGB, compression 0, filter 0, no interlace),
// one IDAT chunk and IEND; each chunk ends with the CRC-32 of its type and data. The pixel rows,
// each preceded by filter byte 0 (none: LZ77 already finds the runs that filters would expose),
// are compressed by deflate.h into a zlib stream (RFC 1950) closed by the Adler-32 of the rows.
// Same Image, same bytes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "tools/render/image.h"

namespace qloss {

// Adler-32 (RFC 1950 section 8.2) of bytes, continuing from adler (1 to start).
uint32_t adler32_update(uint32_t adler, const void* bytes, size_t n);

// The PNG file's bytes.
std::string encode_png(const Image& image);

// Writes encode_png(image) to path atomically (core/io/atomic_file.h), so a reader never sees a
// half-written picture; a failed write (disk full, ...) throws WriteError and keeps the old file.
void write_png(const std::string& path, const Image& image);

}  // namespace qloss
