// test_mesh_io.cpp: every format reads what was written, by our writers or by hand.
#include <doctest/doctest.h>

#include "core/error.h"
#include "geometry/mesh_counts.h"
#include "geometry/read_mesh.h"
#include "geometry/read_ply.h"
#include "geometry/write_obj.h"
#include "geometry/write_ply.h"
#include "io_helpers.h"
#include "mesh_fixtures.h"
#include "tests/test_util.h"

using namespace qloss;
using namespace qloss::test;

namespace {

// A cube with coordinates that need all 17 digits, to test exact round trips.
void odd_cube(MatrixX3d& V, MatrixX3i& F) {
  unit_cube(V, F);
  V = (V * 0.1).array() + 1.0 / 3.0;
  V(5, 2) = -1e-300;
}

}  // namespace

TEST_CASE("geometry: OBJ round trip, and quads, negative indices and vt/vn parts") {
  const std::string dir = temp_dir("obj_io");
  MatrixX3d V, V2;
  MatrixX3i F, F2;
  odd_cube(V, F);
  write_obj(dir + "/cube.obj", V, F);
  read_mesh(dir + "/cube.obj", V2, F2);
  CHECK(F2 == F);
  CHECK((V2 - V).cwiseAbs().maxCoeff() <= 1e-15);  // tinyobjloader's parser is not correctly rounded

  write_bytes(dir + "/quad.OBJ",
              "# a quad and a triangle\nmtllib none.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
              "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\r\nv 0 0 1\nf -1 1 -4\n");
  read_mesh(dir + "/quad.OBJ", V2, F2);
  CHECK(V2.rows() == 5);
  MatrixX3i expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 4, 0, 1;
  CHECK(F2 == expected);
}

TEST_CASE("geometry: binary PLY round trip of a mesh and of a point cloud") {
  const std::string dir = temp_dir("ply_io");
  MatrixX3d V, V2;
  MatrixX3i F, F2;
  odd_cube(V, F);
  write_ply(dir + "/cube.ply", V, F);
  read_mesh(dir + "/cube.ply", V2, F2);
  CHECK(V2 == V);
  CHECK(F2 == F);

  const MatrixX3d N = V.rowwise().normalized();
  MatrixX3u8 colours(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) colours.row(i) << 255, (unsigned char)(i * 30), 0;
  write_point_cloud_ply(dir + "/cloud.ply", V, &N, &colours);
  read_ply(dir + "/cloud.ply", V2, F2);
  CHECK(V2 == V);
  CHECK(F2.rows() == 0);
  write_point_cloud_ply(dir + "/bare.ply", V);
  read_ply(dir + "/bare.ply", V2, F2);
  CHECK(V2 == V);
}

TEST_CASE("geometry: big-endian and ASCII PLY written by hand, with extra properties and elements") {
  const std::string dir = temp_dir("ply_hand");
  const std::string header =
      "ply\nformat binary_big_endian 1.0\ncomment by hand\nelement vertex 4\nproperty float nx\n"
      "property double x\nproperty int16 y\nproperty float z\nproperty list uchar int16 extra\n"
      "property uchar red\nelement edge 1\nproperty int a\nproperty int b\n"
      "element face 1\nproperty uchar flags\nproperty list char uint vertex_indices\nend_header\n";
  std::string body;
  const double x[4] = {0.1, 1.5, -2.25, 3e10};
  for (int v = 0; v < 4; ++v) {
    append_value<float>(body, 7.0f, true);
    append_value<double>(body, x[v], true);
    append_value<int16_t>(body, int16_t(-v), true);
    append_value<float>(body, 0.5f * v, true);
    append_value<uint8_t>(body, 2, true);
    append_value<int16_t>(body, 9, true);
    append_value<int16_t>(body, 9, true);
    append_value<uint8_t>(body, 200, true);
  }
  append_value<int32_t>(body, 0, true);
  append_value<int32_t>(body, 1, true);
  append_value<uint8_t>(body, 1, true);
  append_value<int8_t>(body, 4, true);
  for (uint32_t i : {3u, 2u, 1u, 0u}) append_value<uint32_t>(body, i, true);
  write_bytes(dir + "/big.ply", header + body);

  MatrixX3d V;
  MatrixX3i F;
  read_mesh(dir + "/big.ply", V, F);
  MatrixX3d expected_V(4, 3);
  expected_V << 0.1, 0, 0, 1.5, -1, 0.5, -2.25, -2, 1, 3e10, -3, 1.5;
  MatrixX3i expected_F(2, 3);
  expected_F << 3, 2, 1, 3, 1, 0;
  CHECK(V == expected_V);
  CHECK(F == expected_F);

  write_bytes(dir + "/ascii.ply",
              "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\n"
              "property float z\r\nproperty uchar red\r\nelement face 1\r\n"
              "property list float double vertex_index\r\nend_header\r\n"
              "0.1 0 0 1\r\n1.5 -1 0.5 2\r\n-2.25 -2 1 3\r\n3e10 -3 1.5 4\r\n4 3 2 1 0\r\n");
  read_mesh(dir + "/ascii.ply", V, F);
  CHECK(V == expected_V);
  CHECK(F == expected_F);
}

TEST_CASE("geometry: OFF written by hand, with comments, colours and polygons") {
  const std::string dir = temp_dir("off_hand");
  write_bytes(dir + "/square.off",
              "COFF # coloured\n# counts next\n5 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
              "1 1 0 0 0 255 255  # a comment\n\n0 1 0 1 1 1 1\n0.5 0.5 1 1 1 1 1\n"
              "4 0 1 2 3 0.5 0.5 0.5\n3 4 1 0\n");
  MatrixX3d V;
  MatrixX3i F;
  read_mesh(dir + "/square.off", V, F);
  CHECK(V.rows() == 5);
  CHECK(V(4, 2) == 1.0);
  MatrixX3i expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 4, 1, 0;
  CHECK(F == expected);
  write_bytes(dir + "/inline.off", "OFF 3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2");
  read_mesh(dir + "/inline.off", V, F);
  CHECK(F.rows() == 1);
}

TEST_CASE("geometry: STL binary and ASCII, a cube welds to 8 vertices and 12 faces") {
  const std::string dir = temp_dir("stl");
  MatrixX3d V, V2;
  MatrixX3i F, F2;
  unit_cube(V, F);
  write_bytes(dir + "/cube.stl", binary_stl(V, F));
  read_mesh(dir + "/cube.stl", V2, F2);
  CHECK(V2.rows() == 8);
  CHECK(F2.rows() == 12);
  check_same_triangles(V, F, V2, F2);
  CHECK(V2.row(1) == V.row(F(0, 1)));  // numbered by first appearance: 0, 2, 1, ...

  // A binary file whose header starts with "solid" is still binary.
  std::string solid_header = binary_stl(V, F);
  solid_header.replace(0, 11, "solid cube ");
  write_bytes(dir + "/solid_binary.stl", solid_header);
  read_mesh(dir + "/solid_binary.stl", V2, F2);
  CHECK(V2.rows() == 8);

  std::string ascii = "solid cube\n";
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    ascii += "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k)
      ascii += "      vertex " + std::to_string(V(F(f, k), 0)) + " " + std::to_string(V(F(f, k), 1)) + " " +
               std::to_string(V(F(f, k), 2)) + "\n";
    ascii += "    endloop\n  endfacet\n";
    if (f == 5) ascii += "endsolid cube\nsolid second\n";
  }
  write_bytes(dir + "/ascii.stl", ascii + "endsolid cube\n");
  read_mesh(dir + "/ascii.stl", V2, F2);
  CHECK(V2.rows() == 8);
  check_same_triangles(V, F, V2, F2);

  // mesh_counts: binary from the header, ASCII by its "facet" lines; 3 stored corners each.
  for (const std::string name : {"cube.stl", "solid_binary.stl", "ascii.stl"}) {
    const MeshCounts c = mesh_counts(dir + "/" + name);
    CHECK_MESSAGE(c.triangles == 12, name);
    CHECK_MESSAGE(c.vertices == 36, name);
  }
}

TEST_CASE("geometry: mesh_counts gives the counts the readers read, without reading the mesh") {
  const std::string dir = temp_dir("counts");
  MatrixX3d V, V2;
  MatrixX3i F, F2;
  torus(7, 5, 1.0, 0.3, V, F);  // 35 vertices, 70 triangles
  write_obj(dir + "/t.obj", V, F);
  write_ply(dir + "/t.ply", V, F);
  std::string off = "OFF\n# a comment\n" + std::to_string(V.rows()) + " " + std::to_string(F.rows()) + " 0\n";
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    off += std::to_string(V(v, 0)) + " " + std::to_string(V(v, 1)) + " " + std::to_string(V(v, 2)) + "\n";
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    off += "3 " + std::to_string(F(f, 0)) + " " + std::to_string(F(f, 1)) + " " + std::to_string(F(f, 2)) + "\n";
  write_bytes(dir + "/t.off", off);
  for (const std::string name : {"t.obj", "t.ply", "t.off"}) {
    read_mesh(dir + "/" + name, V2, F2);
    const MeshCounts c = mesh_counts(dir + "/" + name);
    CHECK_MESSAGE(c.vertices == uint64_t(V2.rows()), name);
    CHECK_MESSAGE(c.triangles == uint64_t(F2.rows()), name);
    CHECK(c.file_bytes == bytes_of(dir + "/" + name).size());
  }
  // An OBJ polygon of k corners is k - 2 triangles, as the reader fans it; lines may end in \r\n,
  // and the 1 MiB chunks mesh_counts reads may end inside a line (here: 4 bytes into the first face).
  const std::string vertices = "\r\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  std::string obj = "v 0 0 0\n" + std::string((1 << 20) - 8 - vertices.size() - 4, '#') + vertices;
  obj += "f 1 2 3 4\r\n  f 1 2 3\nvt 0 0\nf 1/1 2/1 3/1 4/1";
  write_bytes(dir + "/quads.obj", obj);
  read_mesh(dir + "/quads.obj", V2, F2);
  const MeshCounts c = mesh_counts(dir + "/quads.obj");
  CHECK(c.vertices == uint64_t(V2.rows()));
  CHECK(c.triangles == uint64_t(F2.rows()));
  CHECK(c.triangles == 5);
  // A header that does not parse gives 0 (the reader names the problem); no file is an error.
  write_bytes(dir + "/bad.off", "OFF\nmany 3 0\n");
  CHECK(mesh_counts(dir + "/bad.off").triangles == 0);
  CHECK_THROWS_WITH_AS(mesh_counts(dir + "/none.ply"), doctest::Contains("none.ply"), Error);
}
