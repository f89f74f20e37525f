// eval_record.cpp: the record of an evaluation's inputs and the check before reusing it (eval_record.h).
#include "tools/experiment/eval_record.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/crc32.h"
#include "core/io/file_bytes.h"
#include "core/io/safetensors.h"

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

}  // namespace

Json evaluation_inputs(const std::string& checkpoint, const std::string& block_dir, const std::vector<Sample>& shapes,
                       double sharp_angle_deg, double sharp_spacing, int64_t points) {
  const std::string bytes = read_file_bytes(checkpoint);
  const std::map<std::string, std::string> meta = parse_safetensors(bytes, checkpoint).metadata;
  Json ck = Json::object();
  ck.set("file", Json::string(fs::path(checkpoint).filename().string()));  // the folder may move
  for (const char* key : {"epoch", "global_step"}) {
    const auto it = meta.find(key);
    QLOSS_CHECK(it != meta.end(), checkpoint, ": no '", key, "' in the metadata (not a checkpoint of qloss train?)");
    ck.set(key, Json::string(it->second));
  }
  const Json id = identity(bytes);
  for (const auto& [key, value] : id.as_object()) ck.set(key, value);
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
