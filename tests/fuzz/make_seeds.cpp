// make_seeds.cpp: writes the generated part of the seed corpus (tests/fuzz/corpus/).
//
//   fuzz_seeds CORPUS_DIR
//
// Small valid files of every format and near-valid variants of them (one thing wrong each), so a
// fuzzer starts next to every branch of the readers. The files are committed; rerun this only to
// change them. Inputs the fuzzers found are added beside them by hand (named crash-* / slow-*).
// Safetensors seeds come in two kinds: as qloss writes them (with a checksum, which a mutation
// almost always breaks) and as Python writes them (no checksum), which lets mutations go deeper.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/io/json.h"
#include "core/io/safetensors.h"
#include "core/io/file_bytes.h"
#include "nn/adam.h"
#include "nn/checkpoint.h"
#include "tests/fuzz/fuzz_entries.h"
#include "tools/train/sample.h"
#include "tools/train/trainer.h"

namespace fs = std::filesystem;
using namespace qloss;

namespace {

std::string bytes_of(const std::vector<float>& xs) {
  return {reinterpret_cast<const char*>(xs.data()), xs.size() * sizeof(float)};
}

std::string bytes_of(const std::vector<int64_t>& xs) {
  return {reinterpret_cast<const char*>(xs.data()), xs.size() * sizeof(int64_t)};
}

std::string le_u32(uint32_t x) { return {char(x), char(x >> 8), char(x >> 16), char(x >> 24)}; }

// A safetensors file without the qloss checksum, laid out as in `tensors` order.
struct RawTensor {
  std::string name, dtype;
  std::vector<int64_t> shape;
  std::string data;
};
std::string python_safetensors(const std::vector<RawTensor>& tensors, const std::map<std::string, std::string>& meta) {
  Json header = Json::object();
  if (!meta.empty()) {
    Json m = Json::object();
    for (const auto& [k, v] : meta) m.set(k, Json::string(v));
    header.set("__metadata__", m);
  }
  std::string data;
  for (const RawTensor& t : tensors) {
    Json shape = Json::array(), offsets = Json::array();
    for (int64_t d : t.shape) shape.push_back(Json::integer(d));
    offsets.push_back(Json::integer(int64_t(data.size()))).push_back(Json::integer(int64_t(data.size() + t.data.size())));
    Json e = Json::object();
    header.set(t.name, e.set("dtype", Json::string(t.dtype)).set("shape", shape).set("data_offsets", offsets));
    data += t.data;
  }
  const std::string text = to_json(header);
  std::string out;
  for (int k = 0; k < 8; ++k) out += char(uint64_t(text.size()) >> (8 * k));
  return out + text + data;
}

// Bytes of the file qloss writes at a scratch path.
template <class Write>
std::string written_by(const fs::path& scratch, Write&& write) {
  write(scratch.string());
  const std::string bytes = read_file_bytes(scratch.string());
  fs::remove(scratch);
  return bytes;
}

const std::string kPlyXyz = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
const std::string kPlyFace = "element face 1\nproperty list uchar int vertex_indices\n";
const std::string kStlAscii =
    "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\n"
    "endfacet\nfacet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\n"
    "endfacet\nendsolid t\n";

std::string binary_stl(const std::string& header, uint32_t count, const std::vector<float>& corners) {
  std::string out = header;
  out.resize(80, ' ');
  out += le_u32(count);
  for (size_t t = 0; t < corners.size() / 9; ++t) {
    out += std::string(12, '\0');
    out += bytes_of(std::vector<float>(corners.begin() + long(9 * t), corners.begin() + long(9 * t + 9)));
    out += std::string(2, '\0');
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  std::map<std::string, std::map<std::string, std::string>> seeds;  // target -> file -> bytes

  seeds["obj"] = {
      {"triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"quad_vt_vn.obj", "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
                         "g part\nusemtl m\nf 1/1/1 2/2/1 3/1/1 4/2/1\nf -4//1 -3//1 -2//1\n"},
      {"crlf_tabs.obj", "v\t0 0 0\r\nv 1 0 0 1\r\nv 0 1 0\r\nf 1 2 3\r\nl 1 2\r\n"},
      {"index_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"two_corners.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"},
  };
  seeds["off"] = {
      {"triangle.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"coff_quad.off", "COFF # colours\n4 1 4\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n1 1 0 0 0 1 1\n0 1 0 1 1 1 1\n"
                        "4 0 1 2 3 255 0 0\n"},
      {"counts_next_line.off", "NOFF\n# comment\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 2 1 0\n"},
      {"huge_count.off", "OFF\n2147483647 1 0\n0 0 0\n"},
      {"index_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"},
  };
  const std::string tri_f32 = bytes_of(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::string face = std::string(1, '\3') + le_u32(0) + le_u32(1) + le_u32(2);
  std::string face_be = std::string(1, '\3');
  for (uint32_t i : {0u, 1u, 2u}) face_be += std::string{char(i >> 24), char(i >> 16), char(i >> 8), char(i)};
  std::string tri_be = tri_f32;  // each float32 byte-swapped
  for (size_t i = 0; i < tri_be.size(); i += 4) std::reverse(tri_be.begin() + long(i), tri_be.begin() + long(i + 4));
  seeds["ply"] = {
      {"ascii.ply", "ply\nformat ascii 1.0\ncomment c\n" + kPlyXyz + kPlyFace + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"binary_le.ply", "ply\nformat binary_little_endian 1.0\n" + kPlyXyz + kPlyFace + "end_header\n" + tri_f32 + face},
      {"binary_be.ply", "ply\nformat binary_big_endian 1.0\n" + kPlyXyz + kPlyFace + "end_header\n" + tri_be + face_be},
      {"extras.ply", "ply\nformat ascii 1.0\nobj_info o\nelement vertex 3\nproperty double x\nproperty uchar red\n"
                     "property double y\nproperty double z\nproperty list uchar float uv\n"
                     "element face 1\nproperty list int uint vertex_index\nproperty ushort flags\n"
                     "element edge 1\nproperty int a\nproperty int b\nend_header\n"
                     "0 1 0 0 2 0.5 0.5\n1 2 0 0 0\n0 3 1 0 1 7\n3 0 1 2 9\n0 1\n"},
      {"point_cloud.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n0 0 0\n1 2 3\n"},
      {"huge_count.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2147483647\nproperty float x\n"
                         "property float y\nproperty float z\nend_header\n" + tri_f32},
      {"huge_list.ply", "ply\nformat binary_little_endian 1.0\n" + kPlyXyz +
                            "element face 1\nproperty list uint int vertex_indices\nend_header\n" + tri_f32 +
                            le_u32(4000000000u) + le_u32(0)},
  };
  const std::vector<float> square = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  seeds["stl"] = {
      {"ascii.stl", kStlAscii},
      {"ascii_two_solids.stl", kStlAscii + "solid u\nfacet normal 0 0 0\nouter loop\nvertex 0 0 1\nvertex 1 0 1\n"
                                           "vertex 0 1 1\nendloop\nendfacet\nendsolid u\n"},
      {"binary.stl", binary_stl("binary", 2, square)},
      {"binary_solid_header.stl", binary_stl("solid but binary", 2, square)},
      {"binary_count_short.stl", binary_stl("binary", 3, square)},
  };

  // Checkpoints of the fuzzer's net, with and without Adam, with and without the checksum.
  fuzz::SmallNet net;
  Adam adam(net.named_parameters());
  const fs::path scratch = fs::temp_directory_path() / "qloss_fuzz_seed.safetensors";
  std::vector<RawTensor> state;
  for (const StateEntry& e : net.state_dict())
    state.push_back(e.counter ? RawTensor{e.name, "I64", {}, bytes_of(std::vector<int64_t>{*e.counter})}
                              : RawTensor{e.name, "F32", e.tensor.shape().vec(),
                                       bytes_of(std::vector<float>(e.tensor.data(), e.tensor.data() + e.tensor.numel()))});
  std::vector<RawTensor> with_adam = state;
  for (const Adam::Slot& s : adam.slots()) {
    with_adam.push_back({"optimizer.exp_avg." + s.name, "F32", s.param.shape().vec(), bytes_of(s.exp_avg)});
    with_adam.push_back({"optimizer.exp_avg_sq." + s.name, "F32", s.param.shape().vec(), bytes_of(s.exp_avg_sq)});
  }
  seeds["safetensors"] = {
      {"checkpoint.safetensors",
       written_by(scratch, [&](const std::string& p) { save_checkpoint(p, net, &adam, {{"epoch", "1"}}); })},
      {"model_only.safetensors", python_safetensors(state, {{"format", "pt"}})},
      {"checkpoint_no_checksum.safetensors", python_safetensors(with_adam, {{"optimizer.steps", "2"}})},
      {"scalar_empty.safetensors",
       python_safetensors({{"s", "I64", {}, bytes_of(std::vector<int64_t>{7})}, {"e", "F32", {0, 3}, ""}}, {})},
      {"header_past_end.safetensors", std::string("\xff\xff\xff\xff\x00\x00\x00\x00{}", 10)},
  };

  Sample tri{"tri", MatrixX3d(4, 3), MatrixX3i(2, 3), {{"source", "seed"}}};
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
  tri.F << 0, 1, 2, 1, 3, 2;
  std::vector<float> v(tri.V.data(), tri.V.data() + tri.V.size());
  std::vector<int64_t> f(tri.F.data(), tri.F.data() + tri.F.size());
  seeds["sample"] = {
      {"sample.safetensors", written_by(scratch, [&](const std::string& p) { save_sample(p, tri); })},
      {"sample_no_checksum.safetensors",
       python_safetensors({{"vertices", "F32", {4, 3}, bytes_of(v)}, {"faces", "I64", {2, 3}, bytes_of(f)}},
                          {{"format", "qloss-sample-1"}, {"name", "tri"}})},
      {"sample_bad_index.safetensors",
       python_safetensors({{"vertices", "F32", {4, 3}, bytes_of(v)}, {"faces", "I64", {1, 3}, bytes_of(std::vector<int64_t>{0, 1, 4})}},
                          {{"format", "qloss-sample-1"}})},
  };

  TrainConfig lite;
  lite.model = model_preset("lite");
  lite.data = "data64";
  TrainConfig paper;
  paper.model = model_preset("paper");
  paper.data = "d\xc3\xa9j\xc3\xa0";
  paper.weights = parse_loss_weights("chamfer=1,quadric=0.5,surface=0.25,normal=0.01,l1=2");
  paper.reduction = Reduction::Mean;
  paper.augment = true;
  seeds["config"] = {
      {"lite.json", config_to_json(lite)},
      {"paper.json", config_to_json(paper)},
      {"json_values.json", R"({"a":[1,-0.5e+3,true,false,null,"\u00e9\ud83d\ude00\n\/"],"b":{"c":[[]],"d":{}}})"},
      {"bad_range.json", std::string(config_to_json(lite)).replace(config_to_json(lite).find("\"k\": 10"), 7, "\"k\": -1")},
  };

  for (const auto& [target, files] : seeds) {
    fs::create_directories(root / target);
    for (const auto& [name, bytes] : files) write_file_bytes((root / target / name).string(), bytes);
    std::printf("%s: %zu seeds\n", target.c_str(), files.size());
  }
  return 0;
}
