// test_train.cpp: `qloss train` on a tiny configuration — bitwise identical at 1 and 2 threads,
// bitwise identical after an interruption and --resume, and a recorded short run reproduced.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/tools/tiny_dataset.h"
#include "nn/layers.h"
#include "tools/bench_step.h"
#include "tools/train/overlap.h"
#include "tools/train/trainer.h"

namespace qloss::test {

namespace fs = std::filesystem;


TEST_CASE("train: 1 and 2 threads give identical metrics and checkpoint bytes") {
  const std::string data = tiny_dataset("threads"), base = temp_dir("train_threads");
  const std::string one = train_fresh(tiny_config(data, base + "/one", 1));
  const std::string two = train_fresh(tiny_config(data, base + "/two", 2));
  CHECK(bytes_of(one + "/metrics.csv") == bytes_of(two + "/metrics.csv"));
  CHECK(bytes_of(one + "/last.safetensors") == bytes_of(two + "/last.safetensors"));
  CHECK_FALSE(fs::exists(one + "/best.safetensors"));  // no epoch is chosen on the test set
  const std::string again = train_fresh(tiny_config(data, base + "/again", 2));
  CHECK(bytes_of(one + "/metrics.csv") == bytes_of(again + "/metrics.csv"));
}

TEST_CASE("train: --resume with more epochs continues and config.json names the new count") {
  const std::string data = tiny_dataset("more_epochs"), base = temp_dir("train_more_epochs");
  TrainConfig w = tiny_config(data, base + "/whole", 1);
  w.epochs = 2;
  const std::string whole = train_fresh(w);
  TrainConfig c = tiny_config(data, base + "/grown", 1);
  c.epochs = 1;
  train_fresh(c);
  const std::string before = bytes_of(c.out + "/config.json");
  c = load_config(c.out + "/config.json");
  c.out = base + "/grown";
  REQUIRE(run_training(c, true) == 0);  // nothing to do: config.json stays as it was
  CHECK(bytes_of(c.out + "/config.json") == before);
  c.epochs = 2;
  REQUIRE(run_training(c, true) == 0);
  CHECK(load_config(c.out + "/config.json").epochs == 2);
  CHECK(bytes_of(c.out + "/config.json") == bytes_of(whole + "/config.json"));
  CHECK(bytes_of(c.out + "/last.safetensors") == bytes_of(whole + "/last.safetensors"));
}

TEST_CASE("train: an interrupted run resumed ends bit-identical to an uninterrupted one") {
  const std::string data = tiny_dataset("resume"), base = temp_dir("train_resume");
  const std::string whole = train_fresh(tiny_config(data, base + "/whole", 2));
  TrainConfig c = tiny_config(data, base + "/cut", 2);
  fs::create_directories(c.out);
  c.stop_after_steps = 3;  // mid-epoch: 4 shapes x 4 variants = 16 per epoch, batches of 3
  REQUIRE(run_training(c, false) == 130);
  c.stop_after_steps = 4;
  REQUIRE(run_training(c, true) == 130);  // stopped again, in the next epoch
  c.stop_after_steps = 0;
  REQUIRE(run_training(c, true) == 0);
  CHECK(bytes_of(whole + "/metrics.csv") == bytes_of(c.out + "/metrics.csv"));
  CHECK(bytes_of(whole + "/last.safetensors") == bytes_of(c.out + "/last.safetensors"));
}

// The recorded run: tests/fixtures/train_regression.csv holds the metrics.csv of this configuration
// and train_regression_machine.txt the build it was recorded with (both written by this test when
// QLOSS_RECORD_REGRESSION=1). On one machine and binary the run is bit-identical (the tests above).
// Another compiler or processor rounds differently — the default build is -march=native, and
// AVX-512 or AVX2 change the order of sums — and training amplifies rounding: a changed last bit
// flips a kNN neighbour or an argmax, which changes every later step. Measured: the fixture recorded
// on an AVX-512 machine was 0.4 % off on an AVX2 one after epoch 1 (5 steps) and 3.6 % after epoch 2.
// So: the same build kind as the recording must agree within 1e-4 relative (another compiler version
// or flags, nothing more); another kind within 10 %, and the test says that the tight check needs a
// recording made on this kind of machine.
static std::string build_kind() {
  std::string kind = "compiler " __VERSION__;
#if defined(__AVX512F__)
  kind += ", avx512f";
#endif
#if defined(__AVX2__)
  kind += ", avx2";
#endif
#if defined(__FMA__)
  kind += ", fma";
#endif
  return kind + "\n";
}

TEST_CASE("train: a short recorded run is reproduced") {
  const std::string data = tiny_dataset("regression");
  const std::string out = train_fresh(tiny_config(data, temp_dir("train_regression") + "/r", 1));
  const std::string got = bytes_of(out + "/metrics.csv"), fixture = fixture_path("train_regression.csv");
  const std::string machine = fixture_path("train_regression_machine.txt");
  if (std::getenv("QLOSS_RECORD_REGRESSION")) {
    std::ofstream(fixture) << got;
    std::ofstream(machine) << build_kind();
  }
  const bool same_kind = bytes_of(machine) == build_kind();
  const double tolerance = same_kind ? 1e-4 : 0.1;
  if (!same_kind)
    MESSAGE("the recorded run was made by another build kind (", bytes_of(machine), "), this is ", build_kind(),
            "so values are checked within 10 %; record with QLOSS_RECORD_REGRESSION=1 for the 1e-4 check");
  std::istringstream a(got), b(bytes_of(fixture));
  std::string la, lb;
  int rows = 0;
  while (std::getline(b, lb)) {
    REQUIRE(std::getline(a, la));
    if (rows++ == 0) {
      CHECK(la == lb);  // the header
      continue;
    }
    std::istringstream ca(la), cb(lb);
    std::string xa, xb;
    while (std::getline(cb, xb, ',')) {
      REQUIRE(std::getline(ca, xa, ','));
      const double va = std::stod(xa), vb = std::stod(xb);
      CHECK_MESSAGE(std::abs(va - vb) <= tolerance * std::abs(vb), "epoch ", rows - 1, ": ", xa, " vs recorded ", xb);
    }
  }
  CHECK(rows == 4);  // header + 3 epochs
}

TEST_CASE("train: --normals and --l1-reduction are kept in config.json and a config without them is area and same") {
  TrainConfig c = tiny_config("d", "o", 1);
  c.normals = NormalWeighting::Uniform;
  c.l1_reduction = Reduction::Mean;
  const std::string text = config_to_json(c);
  const TrainConfig back = config_from_json(text, "config.json");
  CHECK(back.normals == NormalWeighting::Uniform);
  CHECK(back.l1_reduction == Reduction::Mean);
  std::istringstream lines(text);
  std::string line, old;  // a config.json written before the two fields existed
  while (std::getline(lines, line))
    if (line.find("\"normals\"") == std::string::npos && line.find("\"l1_reduction\"") == std::string::npos) old += line + "\n";
  const TrainConfig before = config_from_json(old, "config.json");
  CHECK(before.normals == NormalWeighting::Area);
  CHECK(!before.l1_reduction.has_value());
  CHECK(config_to_json(before).find("\"normals\": \"area\"") != std::string::npos);
  std::string bad = text;
  bad.replace(bad.find("\"uniform\""), 9, "\"angle\"");
  CHECK_THROWS_WITH(config_from_json(bad, "config.json"), doctest::Contains("'normals' must be area or uniform"));
}

TEST_CASE("train: --normals uniform and --l1-reduction mean change the normal and l1 terms") {
  const std::string data = tiny_dataset("conventions"), base = temp_dir("train_conventions");
  TrainConfig c = tiny_config(data, base + "/default", 1);
  c.epochs = 1;
  const std::string plain = bytes_of(train_fresh(c) + "/metrics.csv");
  c.out = base + "/uniform";
  c.normals = NormalWeighting::Uniform;
  const std::string uniform = bytes_of(train_fresh(c) + "/metrics.csv");
  c.out = base + "/l1_mean";
  c.normals = NormalWeighting::Area;
  c.l1_reduction = Reduction::Mean;
  const std::string l1_mean = bytes_of(train_fresh(c) + "/metrics.csv");
  CHECK(plain != uniform);
  CHECK(plain != l1_mean);
}

TEST_CASE("train_step: Adam inside backward and after it give the same losses and bytes") {
  // Three steps of the lite model (fast tier) on two batches of a generated part, once with the
  // fast tier's step (Adam inside the wave sweep, tools/train/overlap.h) and once with the textbook
  // step: every loss, parameter and optimiser moment must agree bit for bit.
  const BenchInput in = bench_input("", 2, 128, 5);
  std::vector<float> state[2];
  std::vector<double> losses[2];
  for (int form = 0; form < 2; ++form) {
    ModelConfig c = model_preset("lite");
    c.points = 125;
    AutoEncoder model(c);
    Rng init(0, 1);
    init_parameters(model, InitScheme::Paper, init);
    model.train();
    Adam opt(model.named_parameters(), AdamOptions{1e-3, 0.9, 0.999, 1e-8, 0.0});
    for (int step = 0; step < 3; ++step) {
      Rng uv = Rng(0, 4).split(uint64_t(step));
      const StepLoss loss{.weights = LossWeights{1.0, 1.0}};
      const LossValues v = form == 0 ? overlapped_step(model, opt, in.batches[size_t(step % 2)], uv, loss)
                                     : textbook_step(model, opt, in.batches[size_t(step % 2)], uv, loss);
      losses[form].push_back(v.total.item());
    }
    for (const Adam::Slot& s : opt.slots()) {
      const std::vector<float> p = s.param.values();
      state[form].insert(state[form].end(), p.begin(), p.end());
      state[form].insert(state[form].end(), s.exp_avg.begin(), s.exp_avg.end());
      state[form].insert(state[form].end(), s.exp_avg_sq.begin(), s.exp_avg_sq.end());
    }
  }
  CHECK(losses[0] == losses[1]);
  REQUIRE(state[0].size() == state[1].size());
  CHECK(std::memcmp(state[0].data(), state[1].data(), state[0].size() * sizeof(float)) == 0);
}

}  // namespace qloss::test
