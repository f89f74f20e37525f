// write_obj.cpp: the OBJ writer (see write_obj.h).
#include "geometry/write_obj.h"

#include <cstdio>

#include "core/io/file_bytes.h"

namespace qloss {

void write_obj(const std::string& path, const MatrixX3d& V, const MatrixX3i& F) {
  std::string text;
  char line[128];
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const int n = std::snprintf(line, sizeof(line), "v %.17g %.17g %.17g\n", V(v, 0), V(v, 1), V(v, 2));
    text.append(line, size_t(n));
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int n = std::snprintf(line, sizeof(line), "f %d %d %d\n", F(f, 0) + 1, F(f, 1) + 1, F(f, 2) + 1);
    text.append(line, size_t(n));
  }
  write_file_bytes(path, text);
}

}  // namespace qloss
