// byte_cursor.h: fixed-size little- or big-endian values from a binary file in memory.
//
// The binary readers (binary PLY, binary STL) walk their file with one ByteCursor. Every error
// it raises starts with "path: byte N:" for the offset at fault. Callers check with need() that
// the bytes of a whole record are there before reading it, so a truncated file is reported
// with what was being read.
#pragma once
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "core/error.h"

namespace qloss {

struct ByteCursor {
  std::string_view bytes;  // the whole file
  std::string path;        // for messages
  size_t pos = 0;          // next byte to read

  uint64_t remaining() const { return bytes.size() - pos; }

  // Fails unless `count` more bytes remain; `what` names what they would hold.
  template <class What>
  void need(uint64_t count, const What& what) const {
    if (count > remaining())
      fail("the file ends early: expected ", count, " bytes for ", what, " but only ", remaining(),
           " remain");
  }

  // The next value of arithmetic type T stored with the given byte order.
  template <class T>
  T read(bool big_endian) {
    static_assert(std::is_arithmetic_v<T>);
    need(sizeof(T), "a value");
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, bytes.data() + pos, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big))
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    pos += sizeof(T);
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }

  template <class... Args>
  [[noreturn]] void fail(const Args&... args) const {
    qloss::fail(path, ": byte ", pos, ": ", args...);
  }
};

}  // namespace qloss
