// sample.cpp: samples as safetensors files, and the split lists of a dataset folder.
#include "tools/sample.h"

#include <filesystem>
#include <cmath>
#include <fstream>

#include "core/error.h"
#include "core/safetensors.h"
#include "tools/cli.h"

namespace qloss {

static const char* kFormat = "qloss-sample-1";

void save_sample(const std::string& path, const Sample& s) {
  std::vector<float> v(size_t(s.V.size()));
  std::vector<int64_t> f(size_t(s.F.size()));
  for (Eigen::Index i = 0; i < s.V.size(); ++i) v[size_t(i)] = float(s.V.data()[i]);
  for (Eigen::Index i = 0; i < s.F.size(); ++i) f[size_t(i)] = s.F.data()[i];
  std::map<std::string, std::string> meta = s.metadata;
  meta["format"] = kFormat;
  meta["name"] = s.name;
  save_safetensors(path,
                   {{"vertices", "F32", {s.V.rows(), 3}, v.data()}, {"faces", "I64", {s.F.rows(), 3}, f.data()}},
                   meta);
}

// The sample in `file`, read from `path`.
static Sample sample_of(const SafetensorsFile& file, const std::string& path) {
  auto format = file.metadata.find("format");
  QLOSS_CHECK(format != file.metadata.end() && format->second == kFormat, path, ": not a qloss sample (expected format ",
              kFormat, ")");
  auto get = [&](const char* name, const char* dtype) -> const Array& {
    auto it = file.arrays.find(name);
    QLOSS_CHECK(it != file.arrays.end(), path, ": sample has no '", name, "' tensor");
    QLOSS_CHECK(it->second.dtype == dtype && it->second.shape.size() == 2 && it->second.shape[1] == 3, path, ": '",
                name, "' must be ", dtype, " of shape [n, 3]");
    return it->second;
  };
  const Array &v = get("vertices", "F32"), &f = get("faces", "I64");
  Sample s;
  s.metadata = file.metadata;
  s.name = file.metadata.count("name") ? file.metadata.at("name") : std::filesystem::path(path).stem().string();
  s.V.resize(v.shape[0], 3);
  s.F.resize(f.shape[0], 3);
  for (size_t i = 0; i < v.f32.size(); ++i) {
    QLOSS_CHECK(std::isfinite(v.f32[i]), path, ": vertex ", i / 3, " has a non-finite coordinate");
    s.V.data()[i] = v.f32[i];
  }
  for (size_t i = 0; i < f.i64.size(); ++i) {
    QLOSS_CHECK(f.i64[i] >= 0 && f.i64[i] < v.shape[0], path, ": face ", i / 3, " has vertex index ", f.i64[i],
                ", out of range for ", v.shape[0], " vertices");
    s.F.data()[i] = int(f.i64[i]);
  }
  return s;
}

Sample load_sample(const std::string& path) { return sample_of(load_safetensors(path), path); }

Sample parse_sample(std::string_view bytes, const std::string& what) {
  return sample_of(parse_safetensors(bytes, what), what);
}

std::string sample_path(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / "samples" / (name + ".safetensors")).string();
}

std::vector<std::string> read_split(const std::string& dir, const std::string& split) {
  const std::string path = (std::filesystem::path(dir) / (split + ".txt")).string();
  std::ifstream in(path);
  QLOSS_CHECK(in, path, ": cannot open (is ", dir, " a dataset folder made by `qloss prep`?)");
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

std::vector<Sample> load_split(const std::string& dir, const std::string& split, int64_t vertices) {
  std::vector<Sample> out;
  for (const std::string& name : read_split(dir, split)) {
    out.push_back(load_sample(sample_path(dir, name)));
    const int64_t n = out.back().V.rows(), want = vertices > 0 ? vertices : out.front().V.rows();
    if (n != want)
      throw UsageError(dir + ": sample '" + name + "' has " + std::to_string(n) + " vertices, expected " +
                       std::to_string(want) + (vertices > 0 ? " (as the train split)" : " (as the first sample)"));
  }
  return out;
}

void check_vertices_for_k(const std::string& what, int64_t vertices, int64_t k) {
  if (vertices <= k)
    throw UsageError(what + ": samples have " + std::to_string(vertices) + " vertices, the model's k = " +
                     std::to_string(k) + " needs more than k (prepare with more --vertices, or lower --k)");
}

}  // namespace qloss
