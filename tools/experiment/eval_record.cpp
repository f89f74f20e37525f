// eval_record.cpp: the record of an evaluation's inputs and the check before reusing it (eval_record.h).
#include "tools/experiment/eval_record.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/crc32.h"
#include "core/io/file_bytes.h"

namespace qloss {

namespace fs = std::filesystem;

namespace {

// {"bytes": size, "crc32": "8 hex digits"} of bytes.
Json identity(const std::string& bytes) {
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", crc32_update(0, bytes.data(), bytes.size()));
  Json j = Json::object();
  j.set("bytes", Json::integer(int64_t(bytes.size())));
  j.set("crc32", Json::string(crc));
  return j;
}

uint32_t shapes_crc(const std::vector<Sample>& shapes) {
  uint32_t crc = 0;
  for (const Sample& s : shapes) {
    const int64_t sizes[] = {int64_t(s.name.size()), int64_t(s.V.rows()), int64_t(s.F.rows())};
    crc = crc32_update(crc, sizes, sizeof sizes);
    crc = crc32_update(crc, s.name.data(), s.name.size());
    crc = crc32_update(crc, s.V.data(), sizeof(double) * size_t(s.V.size()));
    crc = crc32_update(crc, s.F.data(), sizeof(int) * size_t(s.F.size()));
  }
  return crc;
}

// The record's text: the inputs and the eval.csv they gave.
std::string record_text(const Json& inputs, const std::string& eval_csv) {
  Json j = inputs;
  j.set("eval_csv", identity(eval_csv));
  return to_json(j, 2) + "\n";
}

// The "__metadata__" object of a safetensors file's header (core/io/safetensors.h), read alone.
Json safetensors_metadata(const std::string& path, int64_t& file_size) {
  std::error_code ec;
  file_size = int64_t(fs::file_size(path, ec));
  QLOSS_CHECK(!ec, path, ": cannot be read (", ec.message(), ")");
  std::ifstream in(path, std::ios::binary);
  unsigned char n8[8] = {};
  in.read(reinterpret_cast<char*>(n8), 8);
  QLOSS_CHECK(in.good(), path, ": shorter than the 8 bytes of a safetensors header length");
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = n << 8 | n8[i];
  QLOSS_CHECK(n <= uint64_t(file_size) - 8, path, ": byte 0: a header of ", n, " bytes in a file of ", file_size);
  std::string header(size_t(n), '\0');
  in.read(header.data(), std::streamsize(n));
  QLOSS_CHECK(in.good(), path, ": the header cannot be read");
  const Json h = parse_json(header, path + " header", 8);
  const Json* meta = h.find("__metadata__");
  QLOSS_CHECK(meta && meta->is_object(), path, ": no __metadata__ in the header (not a checkpoint of qloss train?)");
  return *meta;
}

}  // namespace

Json evaluation_inputs(const std::string& checkpoint, const std::string& block_dir, const std::vector<Sample>& shapes,
                       double sharp_angle_deg, double sharp_spacing, int64_t points) {
  int64_t size = 0;
  const Json meta = safetensors_metadata(checkpoint, size);
  Json ck = Json::object();
  ck.set("file", Json::string(fs::path(checkpoint).filename().string()));  // the folder may move
  for (const char* key : {"epoch", "global_step"}) {
    const Json* v = meta.find(key);
    QLOSS_CHECK(v && v->is_string(), checkpoint, ": no '", key, "' in the metadata (not a checkpoint of qloss train?)");
    ck.set(key, *v);
  }
  ck.set("bytes", Json::integer(size));
  // The CRC-32 the file carries (over its header and data; checked when the model was loaded), or
  // for a file without one the CRC-32 of its bytes.
  const Json* stored = meta.find("qloss.checksum");
  if (stored && stored->is_string())
    ck.set("qloss.checksum", *stored);
  else
    ck.set("crc32", identity(read_file_bytes(checkpoint)).at("crc32"));
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", shapes_crc(shapes));
  Json block = Json::object();
  block.set("folder", Json::string(block_dir));
  block.set("shapes", Json::integer(int64_t(shapes.size())));
  block.set("crc32", Json::string(crc));
  Json settings = Json::object();
  settings.set("sharp_angle", Json::number(sharp_angle_deg));
  settings.set("sharp_spacing", Json::number(sharp_spacing));
  settings.set("points", Json::integer(points));
  settings.set("qloss_version", Json::string(QLOSS_VERSION));
  Json j = Json::object();
  j.set("checkpoint", ck);
  j.set("block", block);
  j.set("settings", settings);
  return j;
}

std::string checkpoint_position(const Json& inputs) {
  const Json& ck = inputs.at("checkpoint");
  return "epoch " + ck.at("epoch").as_string() + ", step " + ck.at("global_step").as_string();
}

bool evaluation_is_current(const std::string& dir, const Json& inputs) {
  const fs::path record = fs::path(dir) / "source.json", csv = fs::path(dir) / "eval.csv";
  std::error_code ec;
  if (!fs::is_regular_file(record, ec) || !fs::is_regular_file(csv, ec)) return false;
  try {
    return read_file_bytes(record.string()) == record_text(inputs, read_file_bytes(csv.string()));
  } catch (const Error&) {  // unreadable or empty: evaluate again
    return false;
  }
}

void write_evaluation_record(const std::string& dir, const Json& inputs) {
  const fs::path csv = fs::path(dir) / "eval.csv";
  write_file_atomically((fs::path(dir) / "source.json").string(), record_text(inputs, read_file_bytes(csv.string())));
}

}  // namespace qloss
