// test_shipped_model.cpp: data/models/lite, the trained model in the repo — it loads as a model
// folder, and its evaluation of the 6 test parts of `qloss prep --synthetic 64` (the first 64 of
// the demo's 256 parts; never trained on) reproduces check_synthetic64.csv, which MODEL.md quotes.
//
// Tolerance: 1 % of each shape's Chamfer distance and Metro error, 0.02 of its sharp-edge recall.
// The recorded run was on an AVX-512 machine; on AVX2 the fast GEMM kernel adds in another
// register blocking, so outputs may differ in the last bits and a nearest point may change, which
// moves these metrics by far less than that (a wrong or damaged model moves them by far more).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "core/io/file_bytes.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/train/evaluate.h"

namespace qloss::test {

namespace fs = std::filesystem;

TEST_CASE("shipped model: data/models/lite evaluates 6 generated test parts as MODEL.md records") {
  const std::string model = std::string(QLOSS_SOURCE_DIR) + "/data/models/lite";
  REQUIRE(fs::exists(model + "/model.safetensors"));
  const std::string base = temp_dir("shipped_model"), data = base + "/parts", out = base + "/eval";
  // The checkout's path may hold spaces (CI's clone does): every path is quoted.
  const Ran prep = run_qloss("prep --synthetic 64 --out " + shell_quoted(data) + " --threads 2");
  REQUIRE_MESSAGE(prep.code == 0, prep.output);
  const Ran eval = run_qloss("eval " + shell_quoted(model) + " --data " + shell_quoted(data) + " --out " +
                             shell_quoted(out) + " --threads 2");
  REQUIRE_MESSAGE(eval.code == 0, eval.output);
  const std::vector<ShapeMetrics> got = parse_evaluation(read_file_bytes(out + "/eval.csv"), out + "/eval.csv");
  const std::vector<ShapeMetrics> want =
      parse_evaluation(read_file_bytes(model + "/check_synthetic64.csv"), "check_synthetic64.csv");
  REQUIRE(got.size() == want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    CAPTURE(want[i].name);
    CHECK(got[i].name == want[i].name);
    CHECK(std::abs(got[i].chamfer_x1e3 - want[i].chamfer_x1e3) <= 0.01 * want[i].chamfer_x1e3);
    CHECK(std::abs(got[i].metro_x10 - want[i].metro_x10) <= 0.01 * want[i].metro_x10);
    if (!std::isnan(want[i].edge_recall_1pct))
      CHECK(std::abs(got[i].edge_recall_1pct - want[i].edge_recall_1pct) <= 0.02);
  }
}

}  // namespace qloss::test
