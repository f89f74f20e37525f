// deflate.h: compress bytes into a deflate stream (RFC 1951), for the PNG writer (png.h).
//
// The smallest useful compressor: one block with the fixed Huffman codes of RFC 1951 section
// 3.2.6 (no code tables to build or send), and LZ77 matches found through hash chains of 3-byte
// prefixes, as zlib does, but greedily (the longest match at each position, the nearest on ties;
// no lazy matching). Pictures of shapes on white are mostly long runs, which this turns into a
// few bits per 258 bytes: measured on our comparisons and plots, files are 10 to 45 times smaller
// than uncompressed and 15-60% larger than zlib -9. The output depends only on the input.
#pragma once
#include <string>
#include <string_view>

namespace qloss {

// The raw deflate stream (no zlib header or checksum) of `raw`, as one final fixed-Huffman block.
std::string deflate_fixed(std::string_view raw);

}  // namespace qloss
