// fuzz_entries.cpp: the entry functions of fuzz_entries.h.
#include "tests/fuzz/fuzz_entries.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/io/json.h"
#include "core/io/safetensors.h"
#include "geometry/read_obj.h"
#include "geometry/read_off.h"
#include "geometry/read_ply.h"
#include "geometry/read_stl.h"
#include "nn/adam.h"
#include "nn/checkpoint.h"
#include "tools/train/sample.h"
#include "tools/train/trainer.h"

namespace qloss::fuzz {
namespace {

// A broken promise of an accepted file: report it and abort, so the fuzzer keeps the input.
void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz: accepted input breaks a promise: %s\n", what);
  std::abort();
}

void check_mesh(const MatrixX3d& V, const MatrixX3i& F) {
  require(V.allFinite(), "a vertex coordinate is not finite");
  require(F.size() == 0 || (F.minCoeff() >= 0 && F.maxCoeff() < V.rows()), "a face index is out of range");
}

template <void (*parse)(std::string_view, const std::string&, MatrixX3d&, MatrixX3i&)>
void mesh(std::string_view bytes, const char* name) {
  MatrixX3d V;
  MatrixX3i F;
  try {
    parse(bytes, name, V, F);
  } catch (const Error&) {
    return;
  }
  check_mesh(V, F);
}

}  // namespace

void obj(std::string_view bytes) { mesh<parse_obj>(bytes, "fuzz.obj"); }
void ply(std::string_view bytes) { mesh<parse_ply>(bytes, "fuzz.ply"); }
void off(std::string_view bytes) { mesh<parse_off>(bytes, "fuzz.off"); }
void stl(std::string_view bytes) { mesh<parse_stl>(bytes, "fuzz.stl"); }

void safetensors(std::string_view bytes) {
  static SmallNet net;
  static Adam adam(net.named_parameters());
  try {
    const SafetensorsFile file = parse_safetensors(bytes, "fuzz.safetensors");
    for (const auto& [name, a] : file.arrays)
      require(size_t(a.numel()) == (a.dtype == "F32" ? a.f32.size() : a.i64.size()),
              "an array's elements do not match its shape");
    load_checkpoint(file, "fuzz.safetensors", net, &adam);
  } catch (const Error&) {
  }
}

void sample(std::string_view bytes) {
  try {
    const Sample s = parse_sample(bytes, "fuzz.safetensors");
    check_mesh(s.V, s.F);
  } catch (const Error&) {
  }
}

void config(std::string_view bytes) {
  const std::string text(bytes);
  Json j;
  try {
    j = parse_json(text, "config.json");
  } catch (const Error&) {
    return;
  }
  // What the parser accepts, the writer writes, and the parser reads back to the same text.
  for (const int indent : {-1, 2}) {
    const std::string written = to_json(j, indent);
    std::string again;
    try {
      again = to_json(parse_json(written, "written"), indent);
    } catch (const Error&) {
      require(false, "to_json wrote text that parse_json refuses");
    }
    require(again == written, "parse_json(to_json(j)) differs from j");
  }
  TrainConfig c;
  try {
    c = config_from_json(text, "config.json");
  } catch (const Error&) {
    return;
  }
  // An accepted config is written (as `qloss train` does) so that it reads back the same.
  const std::string written = config_to_json(c);
  try {
    require(config_to_json(config_from_json(written, "written")) == written, "a config does not round-trip");
  } catch (const Error&) {
    require(false, "config_to_json wrote a config that config_from_json refuses");
  }
}

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {{"obj", obj},         {"ply", ply},       {"off", off},
                                          {"stl", stl},         {"safetensors", safetensors},
                                          {"sample", sample},   {"config", config}};
  return all;
}

}  // namespace qloss::fuzz
