// test_hostile_inputs.cpp: one table of malformed files across every format qloss reads — OBJ,
// PLY (ASCII and binary), OFF, STL (ASCII and binary), safetensors, checkpoints, samples and
// config.json — each with the fragment its error message must carry.
//
// The rows cover, per format where it applies: truncated files, header counts larger than the
// file, indices of 2^31 and beyond, negative indices, NaN and Inf coordinates, bytes that are not
// UTF-8, a zero-byte file, a directory, a pipe or a device instead of a file, an unreadable file,
// and a safetensors header that points past the end. Every row must throw qloss::Error naming the
// path: never a crash, a hang or an allocation that the file cannot justify. Add a row to test a
// new case. (The table of tests/geometry/test_mesh_io_errors.cpp checks mesh messages in detail.)
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/safetensors.h"
#include "geometry/read_mesh.h"
#include "nn/adam.h"
#include "nn/checkpoint.h"
#include "tests/fuzz/fuzz_entries.h"
#include "tests/test_util.h"
#include "tools/train/sample.h"
#include "tools/train/trainer.h"

using namespace qloss;
namespace fs = std::filesystem;

namespace {

enum class Reader { Mesh, Safetensors, Checkpoint, Sample, Config };

// What sits at the row's path: its bytes, or a kind of path that cannot be read as a file.
enum class Kind { Bytes, Directory, Pipe, Device, Unreadable };

struct Hostile {
  Reader reader;
  const char* name;      // file name in the temp folder (for meshes its extension picks the reader)
  std::string bytes;     // exact contents (Kind::Bytes and Kind::Unreadable)
  const char* expected;  // fragment of the error message
  Kind kind = Kind::Bytes;
};

template <class T>
std::string raw(std::initializer_list<T> xs) {
  std::string s;
  for (T x : xs) s.append(reinterpret_cast<const char*>(&x), sizeof(T));
  return s;
}

// A safetensors file around a hand-written header.
std::string st(const std::string& header, const std::string& data) {
  std::string bytes;
  for (int k = 0; k < 8; ++k) bytes += char(uint64_t(header.size()) >> (8 * k));
  return bytes + header + data;
}

std::string tensor(const char* dtype, const char* shape, size_t begin, size_t end) {
  return std::string(R"({"dtype":")") + dtype + R"(","shape":)" + shape + R"(,"data_offsets":[)" +
         std::to_string(begin) + "," + std::to_string(end) + "]}";
}

// A sample without checksum: 4 vertices (xyz, 12 floats), one or two faces (3 or 6 int64).
std::string sample(const std::vector<float>& xyz, const std::vector<int64_t>& faces) {
  const size_t vb = xyz.size() * 4, fb = faces.size() * 8;
  std::string header = R"({"__metadata__":{"format":"qloss-sample-1"},"vertices":)";
  header += tensor("F32", "[4,3]", 0, vb);
  header += R"(,"faces":)";
  header += tensor("I64", faces.size() == 3 ? "[1,3]" : "[2,3]", vb, vb + fb);
  header += "}";
  return st(header, std::string(reinterpret_cast<const char*>(xyz.data()), vb) +
                        std::string(reinterpret_cast<const char*>(faces.data()), fb));
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

std::string without_tail(std::string bytes, size_t n) { return bytes.substr(0, bytes.size() - n); }

std::vector<Hostile> hostile_files(const std::string& dir) {
  using R = Reader;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  const std::string xyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string ascii_ply = "ply\nformat ascii 1.0\n" + xyz;
  const std::string list_int = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string bin_ply = "ply\nformat binary_little_endian 1.0\n" + xyz;
  const std::string tri_f32 = raw<float>({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const std::string facet = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  const auto stl = [&](uint32_t count, const std::string& records) {
    return std::string(80, ' ') + raw<uint32_t>({count}) + records;
  };
  const std::string record = std::string(12, '\0') + tri_f32 + std::string(2, '\0');
  const std::vector<float> square = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};

  // Files as qloss writes them, to cut short.
  fuzz::SmallNet net;
  Adam adam(net.named_parameters());
  save_checkpoint(dir + "/whole_checkpoint.safetensors", net, &adam, {});
  Sample s{"s", MatrixX3d::Zero(3, 3), MatrixX3i(1, 3), {}};
  s.F << 0, 1, 2;
  save_sample(dir + "/whole_sample.safetensors", s);
  const auto bytes_of = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  TrainConfig lite;
  lite.model = model_preset("lite");
  std::string huge_k = config_to_json(lite);
  huge_k.replace(huge_k.find("\"k\": 10"), 7, "\"k\": 2147483648");

  return {
      // OBJ
      {R::Mesh, "truncated.obj", tri.substr(0, 21), ":3: expected the vertex z coordinate (a number), found the end of the file"},
      {R::Mesh, "index_2p31.obj", tri + "f 1 2 2147483648\n", ":4: expected a vertex index (an integer in [-2147483648, 2147483647]), found '2147483648'"},
      {R::Mesh, "index_wraps.obj", tri + "f 1 2 4294967299\n", ":4: expected a vertex index (an integer in [-2147483648, 2147483647]), found '4294967299'"},
      {R::Mesh, "index_junk.obj", tri + "f 1 2 3x\n", ":4: expected a vertex index (an integer in [-2147483648, 2147483647]), found '3x'"},
      {R::Mesh, "negative.obj", tri + "f -1 -2 -4\n", ":4: expected vertex indices in [0, 3), found -1"},
      {R::Mesh, "inf.obj", "v 0 0 0\nv 0 inf 0\n", ":2: expected the vertex y coordinate to be finite, found 'inf'"},
      {R::Mesh, "not_utf8.obj", "v 0 0 0\nv \xff\xfe 0 0\n", ":2: expected the vertex x coordinate (a number), found '\xff\xfe'"},
      {R::Mesh, "empty.obj", "", ": the file is empty"},
      {R::Mesh, "folder.obj", "", ": expected a file, found a directory", Kind::Directory},
      {R::Mesh, "unreadable.obj", tri, ": cannot open the file for reading", Kind::Unreadable},
      // PLY, ASCII
      {R::Mesh, "count.ply", "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
       ":3: element 'vertex' declares 1000 items of at least 6 bytes each"},
      {R::Mesh, "truncated.ply", ascii_ply + list_int + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1",
       ":13: expected a list length in [0, 2] (what the rest of the file can hold), found 3"},
      {R::Mesh, "index_2p31.ply", ascii_ply + list_int + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2147483648\n",
       ":13: face 0: expected vertex indices in [0, 3), found 2147483648"},
      {R::Mesh, "nan.ply", ascii_ply + "end_header\n0 0 0\n1 nan 0\n0 1 0\n", ":9: expected a property value to be finite, found 'nan'"},
      {R::Mesh, "not_utf8.ply", "ply\nformat ascii 1.0\n\xc0\xaf\nend_header\n", ":3: expected a header line (format, element, property, comment, end_header), found '\xc0\xaf'"},
      {R::Mesh, "empty.ply", "", ": the file is empty"},
      // PLY, binary
      {R::Mesh, "truncated_binary.ply", bin_ply + "end_header\n" + tri_f32.substr(0, 30), ":3: element 'vertex' declares 3 items of at least 12 bytes each, but only 30 bytes"},
      {R::Mesh, "count_binary.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 2147483647\nproperty double x\nproperty double y\nproperty double z\nend_header\n" + tri_f32,
       ":3: element 'vertex' declares 2147483647 items of at least 24 bytes each"},
      {R::Mesh, "list_binary.ply", bin_ply + "element face 1\nproperty list uint int vertex_indices\nend_header\n" + tri_f32 + raw<uint32_t>({4000000000u, 0}),
       "expected 16000000000 bytes for the 4000000000 items of a list"},
      {R::Mesh, "index_2p31_binary.ply", bin_ply + "element face 1\nproperty list uchar uint vertex_indices\nend_header\n" + tri_f32 + "\3" + raw<uint32_t>({0, 1, 0x80000000u}),
       "face 0: expected vertex indices in [0, 3), found 2147483648"},
      {R::Mesh, "negative_binary.ply", bin_ply + list_int + "end_header\n" + tri_f32 + "\3" + raw<int32_t>({0, -1, 2}),
       "face 0: expected vertex indices in [0, 3), found -1"},
      {R::Mesh, "inf_binary.ply", bin_ply + "end_header\n" + raw<float>({0, 0, 0, inf, 0, 0, 0, 1, 0}),
       "vertex 1: expected finite vertex coordinates, found (inf, 0, 0)"},
      // OFF
      {R::Mesh, "count.off", "OFF\n100000000 1 0\n0 0 0\n", ":2: the header declares 100000000 vertices and 1 faces, which need at least 600000002 bytes"},
      {R::Mesh, "count_2p31.off", "OFF\n2147483648 0 0\n", ":2: expected the vertex count in [0, 2147483647], found 2147483648"},
      {R::Mesh, "truncated.off", off + "3 0 1", ":6: expected a face's vertex count in [0, 2], found 3"},
      {R::Mesh, "index_2p31.off", off + "3 0 1 2147483648\n", ":6: expected vertex indices in [0, 3), found 2147483648"},
      {R::Mesh, "negative.off", off + "3 0 -1 2\n", ":6: expected vertex indices in [0, 3), found -1"},
      {R::Mesh, "nan.off", "OFF\n1 0 0\nnan 0 0\n", ":3: expected a vertex x coordinate to be finite, found 'nan'"},
      {R::Mesh, "not_utf8.off", "OFF\n1 0 0\n0 \xed\xa0\x80 0\n", ":3: expected a vertex y coordinate (a number), found '\xed\xa0\x80'"},
      {R::Mesh, "pipe.off", "", ": expected a regular file", Kind::Pipe},
      // STL, ASCII
      {R::Mesh, "truncated_ascii.stl", facet, ":6: expected 'vertex', found the end of the file"},
      {R::Mesh, "nan_ascii.stl", facet + "vertex 0 NaN 0\n", ":6: expected a vertex coordinate to be finite, found 'NaN'"},
      {R::Mesh, "not_utf8_ascii.stl", "solid x\n\x80\x80 normal\n", ":2: expected 'facet' or 'endsolid', found '\x80\x80'"},
      // STL, binary
      {R::Mesh, "truncated_binary.stl", stl(2, record + record.substr(0, 49)), "byte 84: the file ends early: expected 100 bytes for 2 triangles"},
      {R::Mesh, "count_binary.stl", stl(0xFFFFFFFFu, record), "expected 214748364750 bytes for 4294967295 triangles"},
      {R::Mesh, "inf_binary.stl", stl(1, std::string(12, '\0') + raw<float>({0, 0, 0, 1, 0, -inf, 0, 1, 0}) + std::string(2, '\0')),
       "byte 84: expected finite corner coordinates in triangle 0"},
      {R::Mesh, "empty.stl", "", ": the file is empty"},
      // safetensors
      {R::Safetensors, "past_end.safetensors", st("{}", "").replace(4, 1, "\1"), ": byte 0: the header length 4294967298 runs past the end of the file (2 bytes follow)"},
      {R::Safetensors, "offsets_past_end.safetensors", st(R"({"a":)" + tensor("F32", "[2]", 0, 8) + "}", raw<float>({1})),
       ": tensor 'a': data_offsets [0, 8] end past the data buffer of 4 bytes"},
      {R::Safetensors, "huge_shape.safetensors", st(R"({"a":)" + tensor("F32", "[2147483648,2147483648]", 0, 4) + "}", raw<float>({1})),
       ": tensor 'a': shape [2147483648, 2147483648] has more elements than fit in 2^63 bytes"},
      {R::Safetensors, "negative_offset.safetensors", st(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[-4,0]}})", ""),
       ": tensor 'a': data_offsets [-4, 0] do not satisfy 0 <= begin <= end"},
      {R::Safetensors, "truncated.safetensors", "abc", ": byte 0: expected the 8-byte header length, the file has only 3 bytes"},
      {R::Safetensors, "not_utf8.safetensors", st("{\"a\xff\":0}", ""), " header: byte 11: expected valid UTF-8, found byte 0xff"},
      {R::Safetensors, "empty.safetensors", "", ": byte 0: expected the 8-byte header length, the file has only 0 bytes"},
      {R::Safetensors, "folder.safetensors", "", ": expected a file, found a directory", Kind::Directory},
      {R::Safetensors, "/dev/zero", "", "/dev/zero: expected a regular file", Kind::Device},
      {R::Safetensors, "pipe.safetensors", "", ": expected a regular file", Kind::Pipe},
      {R::Safetensors, "unreadable.safetensors", st("{}", ""), "Permission denied", Kind::Unreadable},
      // checkpoints (into the fuzzer's small net)
      {R::Checkpoint, "truncated_checkpoint.safetensors", without_tail(bytes_of(dir + "/whole_checkpoint.safetensors"), 4), "end past the data buffer"},
      {R::Checkpoint, "wrong_shape.safetensors", st(R"({"fc.weight":)" + tensor("F32", "[2,2]", 0, 16) + "}", std::string(16, '\0')),
       ": tensor 'fc.weight' has shape [2, 2], the model expects [2, 3]"},
      // samples
      {R::Sample, "truncated_sample.safetensors", without_tail(bytes_of(dir + "/whole_sample.safetensors"), 4), "end past the data buffer"},
      {R::Sample, "past_end_sample.safetensors", sample(square, {0, 1, 2}).replace(3, 1, "\1"), ": byte 0: the header length 16777"},
      {R::Sample, "nan_sample.safetensors", sample({0, 0, 0, 1, nan, 0, 0, 1, 0, 1, 1, 0}, {0, 1, 2}), ": vertex 1 has a non-finite coordinate"},
      {R::Sample, "index_2p31_sample.safetensors", sample(square, {0, 1, int64_t(1) << 31}), ": face 0 has vertex index 2147483648, out of range for 4 vertices"},
      {R::Sample, "negative_sample.safetensors", sample(square, {0, 1, 2, 3, -1, 2}), ": face 1 has vertex index -1, out of range for 4 vertices"},
      {R::Sample, "empty_sample.safetensors", "", ": byte 0: expected the 8-byte header length, the file has only 0 bytes"},
      {R::Sample, "folder_sample.safetensors", "", ": expected a file, found a directory", Kind::Directory},
      // config.json
      {R::Config, "truncated.json", R"({"model": {"preset": "lite", "k": 1)", ": byte 35: expected ',' or '}' in an object, found the end of the input"},
      {R::Config, "not_utf8.json", "{\"data\": \"\xff\"}", ": byte 10: expected valid UTF-8, found byte 0xff"},
      {R::Config, "huge_k.json", huge_k, ": 'k' must be in [1, 1000], found 2147483648"},
      {R::Config, "inf_lr.json", std::string(config_to_json(lite)).replace(config_to_json(lite).find("\"lr\": "), 6, "\"lr\": 1e999, \"x\": "),
       ": JSON: number 1e999 is out of the double range"},
      {R::Config, "deep.json", std::string(100000, '['), ": byte 64: arrays and objects nested deeper than 64 levels"},
      {R::Config, "empty.json", "", ": the file is empty"},
      {R::Config, "folder.json", "", ": expected a file, found a directory", Kind::Directory},
      {R::Config, "unreadable.json", "{}", ": cannot open the file for reading", Kind::Unreadable},
  };
}

void read_with(Reader reader, const std::string& path) {
  MatrixX3d V;
  MatrixX3i F;
  fuzz::SmallNet net;
  Adam adam(net.named_parameters());
  switch (reader) {
    case Reader::Mesh: read_mesh(path, V, F); break;
    case Reader::Safetensors: load_safetensors(path); break;
    case Reader::Checkpoint: load_checkpoint(path, net, &adam); break;
    case Reader::Sample: load_sample(path); break;
    case Reader::Config: load_config(path); break;
  }
}

}  // namespace

TEST_CASE("hostile inputs: every malformed file of every format is refused with a message that says why") {
  const std::string dir = test::temp_dir("hostile_inputs");
  const auto files = hostile_files(dir);
  CHECK(files.size() >= 30);
  int checked = 0;
  for (const Hostile& h : files) {
    const std::string path = h.kind == Kind::Device ? h.name : dir + "/" + h.name;
    CAPTURE(path);
    switch (h.kind) {
      case Kind::Bytes: write_file(path, h.bytes); break;
      case Kind::Directory: fs::create_directory(path); break;
      case Kind::Pipe: REQUIRE(::mkfifo(path.c_str(), 0600) == 0); break;
      case Kind::Device: REQUIRE(fs::is_character_file(path)); break;
      case Kind::Unreadable:
        if (::geteuid() == 0) {
          MESSAGE("skipped ", std::string(h.name), ": running as root, which chmod 000 does not stop (the pipe, device "
                  "and directory rows still check paths that cannot be read as files)");
          continue;
        }
        write_file(path, h.bytes);
        fs::permissions(path, fs::perms::none);
        break;
    }
    try {
      read_with(h.reader, path);
      FAIL("no error for ", h.name);
    } catch (const Error& e) {
      const std::string message = e.what();
      CAPTURE(message);
      CHECK(message.find(path) != std::string::npos);
      CHECK(message.find(h.expected) != std::string::npos);
    }
    ++checked;
  }
  MESSAGE(checked, " of ", files.size(), " hostile files checked");
}
