// sample.cpp: samples as safetensors files, and the split lists of a dataset folder.
#include "tools/train/sample.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/io/safetensors.h"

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
  const std::string problem = sample_name_problem(s.name);  // commands write files named after it
  QLOSS_CHECK(problem.empty(), path, ": the sample's name ", problem);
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

std::string sample_name_problem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name == ".") return "is '.' (a name is not a path)";
  if (name.find("..") != std::string::npos) return "holds '..' (a name is not a path)";
  if (name.find('/') != std::string::npos) return "holds '/' (a name is not a path)";
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", unsigned(u));
      return std::string("holds the control character ") + code;
    }
  }
  return "";
}

void check_dataset_readable(const std::string& dir, const std::string& split) {
  const std::string path = (std::filesystem::path(dir) / (split + ".txt")).string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);
    return;
  }
  if (errno == ENOENT) throw UsageError(dir + ": no " + split + ".txt (is it a dataset folder made by qloss prep?)");
  fail(path, ": cannot read: ", std::strerror(errno));
}

// Throws unless DIR/samples/<name>.safetensors, symlinks followed, lies inside DIR/samples/ (a
// missing file is reported by its reader).
static void check_inside_samples(const std::string& dir, const std::string& name, const std::string& where) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file = fs::canonical(sample_path(dir, name), ec);
  if (ec) return;
  const fs::path samples = fs::canonical(fs::path(dir) / "samples", ec);
  QLOSS_CHECK(!ec && file.parent_path() == samples, where, ": sample '", name, "' resolves to ", file.string(),
              ", outside ", (fs::path(dir) / "samples").string(), " (a symlink out of the dataset)");
}

std::vector<std::string> read_split(const std::string& dir, const std::string& split) {
  const std::string path = (std::filesystem::path(dir) / (split + ".txt")).string();
  std::ifstream in(path, std::ios::binary);
  QLOSS_CHECK(in, path, ": cannot open: ", std::strerror(errno), " (is ", dir, " a dataset folder made by `qloss prep`?)");
  std::vector<std::string> names;
  int64_t number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(number);
    const std::string problem = sample_name_problem(line);
    QLOSS_CHECK(problem.empty(), where, ": the sample name ", problem);
    check_inside_samples(dir, line, where);
    names.push_back(line);
  }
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
