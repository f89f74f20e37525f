// write_ply.cpp: the binary PLY writers (see write_ply.h).
#include "geometry/write_ply.h"

#include <bit>
#include <cstring>

#include "core/error.h"
#include "core/io/file_bytes.h"

namespace qloss {
namespace {

static_assert(std::endian::native == std::endian::little, "write_ply writes native little-endian values");

template <class T>
void append(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out.append(raw, sizeof(T));
}

std::string header(Eigen::Index points, const std::string& point_properties, Eigen::Index faces) {
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment written by qloss\n";
  h += "element vertex " + std::to_string(points) + "\n" + point_properties;
  if (faces >= 0) h += "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\n";
  return h + "end_header\n";
}

constexpr const char* kXyz = "property double x\nproperty double y\nproperty double z\n";

}  // namespace

void write_ply(const std::string& path, const MatrixX3d& V, const MatrixX3i& F) {
  std::string out = header(V.rows(), kXyz, F.rows());
  out.reserve(out.size() + size_t(V.rows()) * 24 + size_t(F.rows()) * 13);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    for (int c = 0; c < 3; ++c) append(out, V(v, c));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    append<unsigned char>(out, 3);
    for (int c = 0; c < 3; ++c) append<int32_t>(out, F(f, c));
  }
  write_file_bytes(path, out);
}

void write_point_cloud_ply(const std::string& path, const MatrixX3d& P, const MatrixX3d* N,
                           const MatrixX3u8* colours) {
  QLOSS_CHECK(!N || N->rows() == P.rows(), path, ": expected ", P.rows(), " normals, got ", N->rows());
  QLOSS_CHECK(!colours || colours->rows() == P.rows(), path, ": expected ", P.rows(), " colours, got ",
              colours->rows());
  std::string properties = kXyz;
  if (N) properties += "property double nx\nproperty double ny\nproperty double nz\n";
  if (colours) properties += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  std::string out = header(P.rows(), properties, -1);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    for (int c = 0; c < 3; ++c) append(out, P(i, c));
    if (N)
      for (int c = 0; c < 3; ++c) append(out, (*N)(i, c));
    if (colours)
      for (int c = 0; c < 3; ++c) append(out, (*colours)(i, c));
  }
  write_file_bytes(path, out);
}

}  // namespace qloss
