// io_helpers.h: writing hand-made test files, and comparing meshes read back.
//
// write_bytes puts exact bytes into a file; the append_* helpers build binary files one value
// at a time in either byte order; same_triangles checks that two meshes have the same faces
// with the same corner positions (vertex numbering may differ, as after STL welding).
#pragma once
#include <doctest/doctest.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <string>

#include "geometry/mesh.h"

namespace qloss::test {

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

template <class T>
void append_value(std::string& out, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big))
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  out.append(raw, sizeof(T));
}

// A binary STL of the triangles of (V, F): corners as float32 little-endian.
inline std::string binary_stl(const MatrixX3d& V, const MatrixX3i& F) {
  std::string out(80, ' ');
  append_value<uint32_t>(out, uint32_t(F.rows()), false);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) append_value<float>(out, 0.0f, false);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) append_value<float>(out, float(V(F(f, k), c)), false);
    append_value<uint16_t>(out, 0, false);
  }
  return out;
}

inline void check_same_triangles(const MatrixX3d& VA, const MatrixX3i& FA, const MatrixX3d& VB,
                                 const MatrixX3i& FB, double tolerance = 0.0) {
  REQUIRE(FA.rows() == FB.rows());
  for (Eigen::Index f = 0; f < FA.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      REQUIRE(FA(f, k) >= 0);
      REQUIRE(FB(f, k) >= 0);
      REQUIRE(FA(f, k) < VA.rows());
      REQUIRE(FB(f, k) < VB.rows());
      CHECK((VA.row(FA(f, k)) - VB.row(FB(f, k))).cwiseAbs().maxCoeff() <= tolerance);
    }
}

}  // namespace qloss::test
