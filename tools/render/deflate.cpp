// deflate.cpp: greedy hash-chain LZ77 and the fixed Huffman codes of RFC 1951 (deflate.h).
#include "tools/render/deflate.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace qloss {

namespace {

constexpr int kMinMatch = 3, kMaxMatch = 258;
constexpr size_t kWindow = 32768;  // farthest distance deflate can refer back
constexpr int kMaxChain = 32;      // earlier positions tried per match (zlib's level 6 tries 128)
constexpr int kHashBits = 15;

// Bits into bytes, least significant bit first (RFC 1951 section 3.1.1).
struct BitWriter {
  std::string out;
  uint32_t acc = 0;
  int n = 0;
  void put(uint32_t bits, int count) {  // the low `count` bits of bits, LSB first
    acc |= bits << n;
    n += count;
    while (n >= 8) {
      out.push_back(char(acc & 0xFF));
      acc >>= 8;
      n -= 8;
    }
  }
  void put_code(uint32_t code, int length) {  // Huffman codes go most significant bit first
    uint32_t reversed = 0;
    for (int i = 0; i < length; ++i) reversed |= ((code >> i) & 1) << (length - 1 - i);
    put(reversed, length);
  }
  std::string finish() {
    if (n > 0) out.push_back(char(acc & 0xFF));
    return std::move(out);
  }
};

// A literal/length symbol 0 .. 287 in the fixed code (section 3.2.6).
void put_symbol(BitWriter& w, int s) {
  if (s < 144)
    w.put_code(0x30 + s, 8);
  else if (s < 256)
    w.put_code(0x190 + s - 144, 9);
  else if (s < 280)
    w.put_code(s - 256, 7);
  else
    w.put_code(0xC0 + s - 280, 8);
}

// Length 3 .. 258 as symbol 257 .. 285 plus extra bits; distance 1 .. 32768 as a 5-bit code
// 0 .. 29 plus extra bits (the tables of section 3.2.5).
void put_match(BitWriter& w, int length, int distance) {
  static constexpr int kLengthBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                          31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static constexpr int kLengthExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                           2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static constexpr int kDistBase[30] = {1,    2,    3,    4,    5,    7,     9,     13,    17,  25,
                                        33,   49,   65,   97,   129,  193,   257,   385,   513, 769,
                                        1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  int l = 28;
  while (kLengthBase[l] > length) --l;
  put_symbol(w, 257 + l);
  w.put(uint32_t(length - kLengthBase[l]), kLengthExtra[l]);
  int d = 29;
  while (kDistBase[d] > distance) --d;
  w.put_code(uint32_t(d), 5);
  w.put(uint32_t(distance - kDistBase[d]), d < 4 ? 0 : d / 2 - 1);  // extra bits: 0 for codes 0-3, then (code-2)/2
}

}  // namespace

std::string deflate_fixed(std::string_view raw) {
  BitWriter w;
  w.put(1, 1);  // BFINAL: the only block
  w.put(1, 2);  // BTYPE 01: fixed Huffman codes
  const size_t n = raw.size();
  auto hash = [&](size_t i) {
    const uint32_t v = uint8_t(raw[i]) | uint8_t(raw[i + 1]) << 8 | uint32_t(uint8_t(raw[i + 2])) << 16;
    return (v * 2654435761u) >> (32 - kHashBits);  // Knuth's multiplicative hash
  };
  // head[h]: the last position with prefix hash h, plus one (0: none); prev[i % window]: the one
  // before it with the same hash. Every position is inserted, so chains stay complete.
  std::vector<uint32_t> head(size_t(1) << kHashBits, 0), prev(kWindow, 0);
  auto insert = [&](size_t i) {
    if (i + kMinMatch > n) return;
    const uint32_t h = hash(i);
    prev[i % kWindow] = head[h];
    head[h] = uint32_t(i + 1);
  };
  for (size_t i = 0; i < n;) {
    int best = 0;
    size_t best_distance = 0;
    if (i + kMinMatch <= n) {
      const size_t limit = std::min<size_t>(kMaxMatch, n - i);
      uint32_t candidate = head[hash(i)];
      for (int tries = 0; candidate > 0 && tries < kMaxChain && best < int(limit); ++tries) {
        const size_t j = candidate - 1;
        if (i - j > kWindow) break;
        size_t len = 0;
        while (len < limit && raw[j + len] == raw[i + len]) ++len;
        if (int(len) > best) best = int(len), best_distance = i - j;
        candidate = prev[j % kWindow];  // intact: j + window has not been inserted yet
      }
    }
    if (best >= kMinMatch) {
      put_match(w, best, int(best_distance));
      for (int k = 0; k < best; ++k) insert(i + size_t(k));
      i += size_t(best);
    } else {
      put_symbol(w, uint8_t(raw[i]));
      insert(i);
      ++i;
    }
  }
  put_symbol(w, 256);  // end of block
  return w.finish();
}

}  // namespace qloss
