// simplify_mesh.cpp: the driver of compare_meshlab.sh (built by that script, not by CMake).
//
// Usage: simplify_mesh IN TARGET OUT_PREFIX
// Reads IN (obj/ply/off/stl), writes it as OUT_PREFIX_in.ply and _in.obj (MeshLab's headless
// OBJ import crashes; OpenMesh's PLY import rejects doubles), resamples it
// to exactly TARGET vertices with resample_to_count() and writes OUT_PREFIX_ours.ply.
// Prints one line: "vertices faces euler_characteristic boundary_edges output_vertices ms".
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "core/error.h"
#include "geometry/read_mesh.h"
#include "geometry/resample_to_count.h"
#include "geometry/write_obj.h"
#include "geometry/write_ply.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: simplify_mesh IN TARGET OUT_PREFIX\n");
    return 2;
  }
  try {
    const std::string prefix = argv[3];
    qloss::MatrixX3d V, Vs;
    qloss::MatrixX3i F, Fs;
    qloss::read_mesh(argv[1], V, F);
    qloss::write_ply(prefix + "_in.ply", V, F);
    qloss::write_obj(prefix + "_in.obj", V, F);
    const auto start = std::chrono::steady_clock::now();
    qloss::resample_to_count(V, F, std::stoi(argv[2]), Vs, Fs);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    qloss::write_ply(prefix + "_ours.ply", Vs, Fs);
    std::map<std::pair<int, int>, int> edges;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = F(f, k), b = F(f, (k + 1) % 3);
        edges[{std::min(a, b), std::max(a, b)}] += 1;
      }
    int boundary = 0;
    for (const auto& [e, n] : edges) boundary += n == 1;
    const long euler = long(V.rows()) - long(edges.size()) + long(F.rows());
    std::printf("%ld %ld %ld %d %ld %.1f\n", long(V.rows()), long(F.rows()), euler, boundary,
                long(Vs.rows()), ms);
  } catch (const qloss::Error& e) {
    std::fprintf(stderr, "simplify_mesh: %s\n", e.what());
    return 1;
  }
  return 0;
}
