// test_mesh_io_errors.cpp: hostile files give a qloss::Error that names the file, the place and
// what was expected; nothing crashes, hangs or allocates what the file cannot hold.
//
// One table: each row is a file (name and exact bytes) and the fragments its error must carry.
// Add a row to test a new case.
#include <doctest/doctest.h>

#include <filesystem>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/read_mesh.h"
#include "io_helpers.h"
#include "mesh_fixtures.h"
#include "tests/test_util.h"

using namespace qloss;
using namespace qloss::test;

namespace {

struct HostileFile {
  const char* name;       // file name in the temp folder (its extension picks the reader)
  std::string bytes;      // exact contents
  const char* where;      // the place the message must name ("" when the file has no place)
  const char* expected;   // fragment of what the message says was expected
};

std::string binary_ply(const std::string& elements, const std::string& body) {
  return "ply\nformat binary_little_endian 1.0\n" + elements + "end_header\n" + body;
}

std::string le_u32(uint32_t x) {
  std::string s;
  append_value<uint32_t>(s, x, false);
  return s;
}

std::string le_f32s(std::initializer_list<float> xs) {
  std::string s;
  for (float x : xs) append_value<float>(s, x, false);
  return s;
}

std::vector<HostileFile> hostile_files() {
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const std::string cube_stl = binary_stl(V, F);
  std::string inf_stl = binary_stl(V, F);
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(inf_stl.data() + 84 + 50 * 2 + 12 + 4, &inf, 4);  // triangle 2, corner 0, y
  const std::string vertex_xyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string tri_body = le_f32s({0, 0, 0, 1, 0, 0, 0, 1, 0});
  return {
      {"empty.off", "", "", "the file is empty"},
      {"unknown.xyz", "1 2 3\n", "", "unknown mesh file extension '.xyz'"},
      {"index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", ":6:", "in [0, 3), found 3"},
      {"negative.ply",
       "ply\nformat ascii 1.0\n" + vertex_xyz +
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
       ":13:", "in [0, 3), found -1"},
      {"nan.obj", "v 0 0 0\nv nan 1 0\nv 0 1 0\nf 1 2 3\n", ":2:", "x coordinate to be finite, found 'nan'"},
      {"word.obj", "v 0 0 0\nv 1 0 0\nv 0 one 0\nf 1 2 3\n", ":3:", "y coordinate (a number), found 'one'"},
      {"inf.stl", inf_stl, "byte 184", "finite corner coordinates in triangle 2"},
      {"truncated.stl", cube_stl.substr(0, 84 + 50 * 2 + 7), "byte 84", "600 bytes for 12 triangles"},
      {"truncated_header.stl", cube_stl.substr(0, 50), "byte 0", "84 bytes for the 80-byte header"},
      {"truncated.ply", binary_ply(vertex_xyz, tri_body.substr(0, 30)), ":3:",
       "declares 3 items of at least 12 bytes each, but only 30 bytes"},
      {"huge_count.ply", binary_ply("element vertex 2147483647\nproperty double x\nproperty double y\n"
                                    "property double z\n", tri_body),
       ":3:", "declares 2147483647 items"},
      {"huge_list.ply",
       binary_ply(vertex_xyz + "element face 1\nproperty list uint int vertex_indices\n",
                  tri_body + le_u32(4000000000u) + le_u32(0)),
       "byte ", "16000000000 bytes for the 4000000000 items of a list"},
      {"huge_off.off", "OFF\n100000000 1 0\n0 0 0\n", ":2:", "need at least 600000002 bytes"},
      {"two_corners.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", ":3:", "at least 3 vertices, found 2"},
      {"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4:", "found 0 or a non-number"},
      {"forward.obj", "v 0 0 0\nv 1 0 0\n\nv 0 1 0\nf 1 2 5\n", ":5:", "in [0, 3), found 4"},
      {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 0\n", ":3:", "expected 'end_header'"},
      {"no_z.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
       ":3:", "scalar property 'z'"},
      {"bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", ":4:",
       "expected a PLY type"},
      {"not.ply", "solid\n", ":1:", "expected 'ply' as the first line"},
      {"fraction.ply",
       "ply\nformat ascii 1.0\n" + vertex_xyz +
           "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n",
       ":13:", "expected a vertex index (a whole number), found 1.5"},
      {"short_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", ":6:", "at least 3 vertices, found 2"},
      {"bad_keyword.stl", "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n"
                          " vertex 0 1 0\n endloop\n endfacet\n facets\n",
       ":9:", "expected 'facet' or 'endsolid', found 'facets'"},
      {"ascii_stl_end.stl", "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n", ":5:",
       "expected 'vertex', found the end of the file"},
      {"off_nan.off", "OFF\n1 0 0\n0 inf 0\n", ":3:", "y coordinate to be finite"},
      {"ply_binary_nan.ply", binary_ply(vertex_xyz, le_f32s({0, 0, 0, 1, 0, 0, 0, NAN, 0})), "byte ",
       "vertex 2: expected finite vertex coordinates"},
      {"ply_short_body.ply",
       binary_ply(vertex_xyz + "element face 1\nproperty list uchar int vertex_indices\n",
                  tri_body + std::string(1, '\3') + le_u32(0)),
       "byte 206", "12 bytes for the 3 items of a list"},
  };
}

}  // namespace

TEST_CASE("geometry: hostile mesh files give errors that name the file, the place and the expectation") {
  const std::string dir = temp_dir("hostile");
  const auto files = hostile_files();
  CHECK(files.size() >= 12);
  for (const HostileFile& h : files) {
    const std::string path = dir + "/" + h.name;
    write_bytes(path, h.bytes);
    CAPTURE(path);
    MatrixX3d V;
    MatrixX3i F;
    try {
      read_mesh(path, V, F);
      FAIL("no error for ", h.name);
    } catch (const Error& e) {
      const std::string message = e.what();
      CAPTURE(message);
      CHECK(message.find(path) != std::string::npos);
      CHECK(message.find(h.where) != std::string::npos);
      CHECK(message.find(h.expected) != std::string::npos);
    }
  }
}

TEST_CASE("geometry: a missing file or a directory is refused by name") {
  const std::string dir = temp_dir("hostile_paths");
  std::filesystem::create_directory(dir + "/folder.obj");
  for (const auto& [name, expected] : {std::pair{"missing.ply", "no such file"},
                                       std::pair{"folder.obj", "expected a file, found a directory"}}) {
    const std::string path = dir + "/" + name;
    MatrixX3d V;
    MatrixX3i F;
    CHECK_THROWS_WITH_AS(read_mesh(path, V, F), doctest::Contains((path + ": " + expected).c_str()), Error);
  }
}

TEST_CASE("geometry: mutated and truncated mesh files either read or throw qloss::Error") {
  const std::string dir = temp_dir("fuzz");
  MatrixX3d V;
  MatrixX3i F;
  unit_cube(V, F);
  const std::string seeds[][2] = {
      {"seed.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 1\nf 1/1 2/1 3/1 4/1\nf -1 -2 -3\n"},
      {"seed.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 1 2 3\n"},
      {"seed.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"seed_binary.ply", binary_ply("element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\n",
                                     le_f32s({0, 0, 0, 1, 0, 0, 0, 1, 0}) + std::string(1, '\3') + le_u32(0) +
                                         le_u32(1) + le_u32(2))},
      {"seed.stl", binary_stl(V, F)},
      {"seed_ascii.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                         "endloop\nendfacet\nendsolid s\n"}};
  Rng rng(11, 0);
  int errors = 0, reads = 0;
  for (const auto& [name, bytes] : seeds) {
    for (int trial = 0; trial < 150; ++trial) {
      std::string mutated = bytes;
      const int edits = 1 + int(rng.below(4));
      for (int e = 0; e < edits; ++e) {
        const size_t at = rng.below(uint32_t(mutated.size()));
        switch (rng.below(4)) {
          case 0: mutated[at] = char(rng.below(256)); break;                       // any byte
          case 1: mutated[at] = "0123456789-.e \n/"[rng.below(16)]; break;          // plausible text
          case 2: mutated.resize(at + 1); break;                                    // truncate
          default: mutated.insert(at, mutated.substr(at, rng.below(8))); break;     // repeat a bit
        }
      }
      const std::string path = dir + "/" + std::to_string(trial) + "_" + name;
      write_bytes(path, mutated);
      try {
        MatrixX3d U;
        MatrixX3i G;
        read_mesh(path, U, G);
        ++reads;
        REQUIRE(U.allFinite());
        REQUIRE((G.size() == 0 || (G.minCoeff() >= 0 && G.maxCoeff() < U.rows())));
      } catch (const Error& e) {
        ++errors;
        CHECK(std::string(e.what()).find(path) != std::string::npos);
      }
    }
  }
  MESSAGE(reads, " mutated files read, ", errors, " refused");
  CHECK(errors > 0);
}
