// test_bench.cpp: `qloss bench` runs a tiny training-step benchmark and reports what it promises —
// the JSON keys, stages that add up to the median step, FLOP counts (the paper model's naive count
// is the baseline README's 172 GFLOP at batch 4) — on the shared mesh, a refined mesh and the
// generated stand-in part. Times are not checked: they are measurements, not test results.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/json.h"
#include "tools/bench_step.h"
#include "tools/commands.h"
#include "tests/test_util.h"

namespace qloss::test {

// Runs `qloss bench ARGS --json FILE` in this process and returns the parsed JSON.
static Json run_bench(std::vector<std::string> args) {
  const std::string json = temp_dir("bench") + "/bench.json";
  args.insert(args.begin(), {"qloss", "bench"});
  args.insert(args.end(), {"--json", json});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  REQUIRE(kBenchCommand.run(int(argv.size()), argv.data()) == 0);
  std::ifstream in(json);
  std::stringstream text;
  text << in.rdbuf();
  return parse_json(text.str(), json);
}

static void check_report(const Json& j, int64_t steps) {
  for (const char* key : {"what", "preset", "params", "batch", "points", "output_points", "threads", "input",
                          "input_points", "step_s", "median_s", "min_s", "max_s", "median_step_s", "stages_s",
                          "flop_naive", "flop_executed", "gflops_naive", "gflops_executed", "sgemm_gflops",
                          "peak_rss_mb", "stages_serial_s", "stages_waiting_s", "stages_products_s",
                          "median_step_serial_s", "median_step_waiting_s", "median_step_products_s",
                          "gflops_in_products"})
    CHECK_MESSAGE(j.find(key) != nullptr, "missing key ", key);
  CHECK(j.at("what").as_string() == "train_step");
  CHECK(int64_t(j.at("step_s").as_array().size()) == steps);
  CHECK(j.at("min_s").as_double() <= j.at("median_s").as_double());
  CHECK(j.at("median_s").as_double() <= j.at("max_s").as_double());
  double sum = 0.0;
  for (const char* stage :
       {"knn", "edge features", "encoder convs", "decoder", "loss", "backward", "optimiser", "other"})
    CHECK_MESSAGE(j.at("stages_s").find(stage) != nullptr, "missing stage ", stage);
  for (const auto& [name, seconds] : j.at("stages_s").as_object()) sum += seconds.as_double();
  CHECK(sum == doctest::Approx(j.at("median_step_s").as_double()).epsilon(1e-6));
  // Per stage: serial seconds and products (thread-seconds / T) are parts of the stage's seconds;
  // waiting thread-seconds at most T times them.
  const double T = double(j.at("threads").as_int64());
  double products = 0.0;
  for (const auto& [name, seconds] : j.at("stages_s").as_object()) {
    CAPTURE(name);
    const double st = seconds.as_double(), slack = 1e-6 + 1e-6 * st;
    CHECK(j.at("stages_serial_s").at(name).as_double() <= st + slack);
    CHECK(j.at("stages_serial_s").at(name).as_double() >= -slack);
    CHECK(j.at("stages_waiting_s").at(name).as_double() <= T * st + slack);
    CHECK(j.at("stages_products_s").at(name).as_double() <= st + slack);
    products += j.at("stages_products_s").at(name).as_double();
  }
  CHECK(products == doctest::Approx(j.at("median_step_products_s").as_double()).epsilon(1e-6));
  CHECK(j.at("median_step_products_s").as_double() > 0.0);
  CHECK(j.at("stages_s").at("backward").as_double() > 0.0);
  CHECK(j.at("flop_executed").as_double() > 0.0);
  CHECK(j.at("flop_executed").as_double() <= j.at("flop_naive").as_double());
  CHECK(j.at("sgemm_gflops").as_double() > 0.0);
  CHECK(j.at("peak_rss_mb").as_double() > 0.0);
}

TEST_CASE("the naive FLOP count of the paper model at batch 4 is the baseline README's 172 GFLOP") {
  ModelConfig c = model_preset("paper");
  CHECK(step_flops(c, 4, 2500).naive * 1e-9 == doctest::Approx(172.3).epsilon(0.001));
  CHECK(step_flops(c, 16, 2500).naive * 1e-9 == doctest::Approx(689.3).epsilon(0.001));
}

TEST_CASE("bench: a lite step on a vertex subset of the shared mesh") {
  const std::string mesh = shared_path("data/abc/nitinagarwal__QuadricLoss/sample.obj");
  if (mesh.empty()) return skip("../shared/data/abc not found");
  const Json j = run_bench(
      {"--preset", "lite", "--batch", "2", "--points", "256", "--steps", "1", "--warmup", "0", "--mesh", mesh.c_str()});
  check_report(j, 1);
  CHECK(j.at("input").as_string().find("sample.obj") != std::string::npos);
  CHECK(j.at("input_points").as_string().find("random subset of 256") != std::string::npos);
  CHECK(j.at("output_points").as_int64() == 250);
}

TEST_CASE("bench: the generated part, refined to more points than it has") {
  const Json j = run_bench(
      {"--preset", "lite", "--batch", "2", "--points", "2600", "--steps", "2", "--warmup", "1", "--mesh", "part"});
  check_report(j, 2);
  CHECK(j.at("input").as_string().find("generated part") != std::string::npos);
  CHECK(j.at("input_points").as_string().find("refined to 2600") != std::string::npos);
  CHECK(j.at("output_points").as_int64() == 2600);
}

}  // namespace qloss::test
