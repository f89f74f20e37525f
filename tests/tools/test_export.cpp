// test_export.cpp: `qloss export` (a run's model alone, as a model folder) and the commands that
// take a model folder in place of a run folder; `qloss train --init-from`.
#include <doctest/doctest.h>

#include <filesystem>

#include "core/io/file_bytes.h"
#include "core/io/safetensors.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"

namespace qloss::test {

namespace fs = std::filesystem;

TEST_CASE("export: the model alone evaluates as its run does, and --init-from starts a run from it") {
  const std::string data = tiny_dataset("export"), base = temp_dir("export");
  const std::string run = base + "/run", model = base + "/model";
  REQUIRE(run_qloss(train_flags(data, run)).code == 0);
  const Ran exported = run_qloss("export " + run + " --out " + model);
  REQUIRE_MESSAGE(exported.code == 0, exported.output);

  // No optimiser state, the same model tensors, the checkpoint's epoch kept.
  const SafetensorsFile last = load_safetensors(run + "/last.safetensors");
  const SafetensorsFile alone = load_safetensors(model + "/model.safetensors");
  size_t model_tensors = 0;
  for (const auto& [name, tensor] : last.arrays) {
    if (name.rfind("optimizer.", 0) == 0) {
      CHECK_MESSAGE(alone.arrays.count(name) == 0, name);
      continue;
    }
    ++model_tensors;
    REQUIRE_MESSAGE(alone.arrays.count(name) == 1, name);
    const Array& copy = alone.arrays.at(name);
    CHECK_MESSAGE((copy.f32 == tensor.f32 && copy.i64 == tensor.i64), name);
  }
  CHECK(alone.arrays.size() == model_tensors);
  CHECK(alone.metadata.at("epoch") == last.metadata.at("epoch"));
  CHECK(read_file_bytes(model + "/config.json") == read_file_bytes(run + "/config.json"));
  CHECK(read_file_bytes(model + "/metrics.csv") == read_file_bytes(run + "/metrics.csv"));

  // The model folder in place of the run folder: the same evaluation, byte for byte.
  REQUIRE(run_qloss("eval " + run + " --data " + data + " --out " + base + "/eval_run --threads 1").code == 0);
  REQUIRE(run_qloss("eval " + model + " --data " + data + " --out " + base + "/eval_model --threads 1").code == 0);
  CHECK(read_file_bytes(base + "/eval_model/eval.csv") == read_file_bytes(base + "/eval_run/eval.csv"));

  // --init-from: with 0 epochs the run's first checkpoint is the model's weights, and config.json
  // says where they came from.
  const std::string tuned = base + "/tuned";
  const Ran r = run_qloss(train_flags(data, tuned, 0) + " --init-from " + model);
  REQUIRE_MESSAGE(r.code == 0, r.output);
  const SafetensorsFile start = load_safetensors(tuned + "/last.safetensors");
  for (const auto& [name, tensor] : alone.arrays) {
    const Array& first = start.arrays.at(name);
    CHECK_MESSAGE((first.f32 == tensor.f32 && first.i64 == tensor.i64), name);
  }
  CHECK(read_file_bytes(tuned + "/config.json").find("\"init_from\": \"" + model + "\"") != std::string::npos);

  // A model of other settings does not load, naming the tensor; a missing folder is refused first.
  const Ran other = run_qloss(train_flags(data, base + "/other", 0) + " --embedding 8 --init-from " + model);
  CHECK(other.code == 1);
  CHECK_MESSAGE(other.output.find("shape") != std::string::npos, other.output);
  const Ran missing = run_qloss(train_flags(data, base + "/missing", 0) + " --init-from " + base + "/nothing");
  CHECK(missing.code == 1);
  CHECK_MESSAGE(missing.output.find("no such file or folder") != std::string::npos, missing.output);
  CHECK_FALSE(fs::exists(base + "/missing/config.json"));
}

}  // namespace qloss::test
