// test_train_options.cpp: the encoder's point subset (--encoder-points) and BatchNorm statistics
// recomputed for the current weights (--bn-stats recompute, tools/train/update_bn.h); the epochs chosen to
// fit a time budget (--time-budget, --lr-step P%).
#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "core/io/file_bytes.h"
#include "core/ops.h"
#include "nn/batchnorm.h"
#include "nn/checkpoint.h"
#include "tools/train/update_bn.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/render/metrics_csv.h"
#include "tools/train/trainer.h"

namespace qloss::test {

// The columns of a run's metrics.csv whose names start with `prefix` (tools/render/metrics_csv.h).
static std::vector<std::vector<double>> columns(const std::string& run, const std::string& prefix) {
  const MetricsTable m = read_metrics_csv(run + "/metrics.csv");
  std::vector<std::vector<double>> out;
  for (size_t i = 0; i < m.columns.size(); ++i)
    if (m.columns[i].rfind(prefix, 0) == 0) out.push_back(m.values[i]);
  REQUIRE(!out.empty());
  return out;
}

static ModelConfig small_model(int64_t encoder_points) {
  ModelConfig m;
  m.k = 3;
  m.edge_widths = {4, 4, 4, 8};
  m.embedding = 8;
  m.latent = 4;
  m.patches = 2;
  m.points = 8;
  m.encoder_points = encoder_points;
  return m;
}

TEST_CASE("encoder_input: all points by default, a strided subset in eval, a random one in training") {
  Rng data(5, 0);
  std::vector<float> v(2 * 10 * 3);
  for (float& x : v) x = data.uniform(-1.0f, 1.0f);
  const Tensor x = Tensor::from({2, 10, 3}, v);
  CHECK(AutoEncoder(small_model(0)).encoder_input(x, nullptr).impl() == x.impl());
  CHECK(AutoEncoder(small_model(10)).encoder_input(x, nullptr).impl() == x.impl());

  const AutoEncoder m(small_model(4));
  const Tensor eval = m.encoder_input(x, nullptr);
  REQUIRE(eval.size(1) == 4);
  for (int64_t b = 0; b < 2; ++b)
    for (int64_t i = 0; i < 4; ++i)
      for (int d = 0; d < 3; ++d)  // points 0, 2, 5, 7 of 10
        CHECK(eval.data()[(b * 4 + i) * 3 + d] == x.data()[(b * 10 + i * 10 / 4) * 3 + d]);

  const Rng rng(9, 4);
  const Tensor a = m.encoder_input(x, &rng), again = m.encoder_input(x, &rng);
  CHECK(a.values() == again.values());  // rng does not advance
  const Rng other(10, 4);
  CHECK(a.values() != m.encoder_input(x, &other).values());
  for (int64_t b = 0; b < 2; ++b) {
    std::set<int64_t> rows;
    for (int64_t i = 0; i < 4; ++i) {
      int64_t found = -1;  // the input row this output row copies
      for (int64_t j = 0; j < 10; ++j)
        if (std::equal(x.data() + (b * 10 + j) * 3, x.data() + (b * 10 + j + 1) * 3, a.data() + (b * 4 + i) * 3))
          found = j;
      CHECK(found >= 0);
      rows.insert(found);
    }
    CHECK(rows.size() == 4);  // without replacement
  }
  CHECK_THROWS_WITH(AutoEncoder(small_model(3)), doctest::Contains("encoder_points (3) must exceed k (3)"));
}

TEST_CASE("update_bn_statistics: the running statistics become the mean of the batch statistics") {
  BatchNorm1d bn(2);
  bn.num_batches_tracked = 17;
  bn.eval();
  const std::vector<std::vector<float>> batches = {{1, 10, 3, 14, 8, 9}, {-2, 0, 4, 1}};  // (B, 2) rows
  update_bn_statistics(bn, 2, [&](int64_t t) {
    const std::vector<float>& b = batches[size_t(t)];
    bn.forward(Tensor::from({int64_t(b.size() / 2), 2}, b));
  });
  for (int c = 0; c < 2; ++c) {
    double mean_sum = 0, var_sum = 0;
    for (const std::vector<float>& b : batches) {
      const size_t n = b.size() / 2;
      double m = 0, v = 0;
      for (size_t i = 0; i < n; ++i) m += b[2 * i + size_t(c)] / double(n);
      for (size_t i = 0; i < n; ++i) v += std::pow(b[2 * i + size_t(c)] - m, 2) / double(n - 1);
      mean_sum += m, var_sum += v;
    }
    CHECK(bn.running_mean.data()[c] == doctest::Approx(mean_sum / 2).epsilon(1e-6));
    CHECK(bn.running_var.data()[c] == doctest::Approx(var_sum / 2).epsilon(1e-6));
  }
  CHECK(bn.num_batches_tracked == 17);
  CHECK(bn.momentum == 0.1f);
  CHECK(!bn.is_training());
}

TEST_CASE("train: --bn-stats recompute trains the same weights and changes only eval-mode results") {
  const std::string data = tiny_dataset("bn_stats"), base = temp_dir("train_bn_stats");
  TrainConfig c = tiny_config(data, base + "/ema", 1);
  const std::string ema = train_fresh(c);
  c.out = base + "/recompute";
  c.bn_stats = "recompute";
  const std::string recompute = train_fresh(c);
  CHECK(columns(ema, "train_") == columns(recompute, "train_"));
  CHECK(columns(ema, "test_") != columns(recompute, "test_"));
  AutoEncoder a(c.model), b(c.model);
  load_checkpoint(ema + "/last.safetensors", a, nullptr);
  load_checkpoint(recompute + "/last.safetensors", b, nullptr);
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  for (size_t i = 0; i < pa.size(); ++i) CHECK_MESSAGE(pa[i].second.values() == pb[i].second.values(), pa[i].first);
  const auto ba = a.named_buffers(), bb = b.named_buffers();
  int64_t recomputed = 0;  // every BatchNorm's, in the plain layers and inside the fused blocks
  for (size_t i = 0; i < ba.size(); ++i) {
    CHECK_MESSAGE(ba[i].second.values() != bb[i].second.values(), ba[i].first);
    recomputed += ba[i].second.values() != bb[i].second.values();
  }
  CHECK(recomputed == 2 * (4 + 1 + 1 + 3 * c.model.patches));  // running mean and var of every BatchNorm
  CHECK(config_from_json(bytes_of(recompute + "/config.json"), "config.json").bn_stats == "recompute");
  CHECK(bytes_of(ema + "/config.json").find("\"bn_stats\"") == std::string::npos);  // ema runs' config.json as before
  c.out = base + "/two_threads";
  c.threads = 2;
  CHECK(bytes_of(train_fresh(c) + "/last.safetensors") == bytes_of(recompute + "/last.safetensors"));
}

TEST_CASE("train: --encoder-points trains on subsets, is kept in config.json and is thread-count independent") {
  const std::string data = tiny_dataset("encoder_points"), base = temp_dir("train_encoder_points");
  TrainConfig c = tiny_config(data, base + "/all", 1);
  const std::string all = train_fresh(c);
  c.model.encoder_points = 10;  // of the spheres' 18 vertices
  c.out = base + "/one";
  const std::string one = train_fresh(c);
  CHECK(bytes_of(all + "/metrics.csv") != bytes_of(one + "/metrics.csv"));
  CHECK(config_from_json(bytes_of(one + "/config.json"), "config.json").model.encoder_points == 10);
  CHECK(config_from_json(bytes_of(all + "/config.json"), "config.json").model.encoder_points == 0);
  c.out = base + "/two";
  c.threads = 2;
  const std::string two = train_fresh(c);
  CHECK(bytes_of(one + "/metrics.csv") == bytes_of(two + "/metrics.csv"));
  CHECK(bytes_of(one + "/last.safetensors") == bytes_of(two + "/last.safetensors"));
}

// A budget far larger than the run: the count is the most allowed (3), the lr step 2 of 3 epochs
// (lr_step_fraction 0.6), and the run is byte for byte the one trained with --epochs 3 --lr-step 2,
// config.json included (the budget is gone from it once the count is chosen).
TEST_CASE("train --time-budget: the chosen count goes into config.json and the run is an ordinary one") {
  const std::string data = tiny_dataset("budget"), base = temp_dir("train_budget");
  TrainConfig fixed = tiny_config(data, base + "/fixed", 1);
  fixed.lr_step = 2;
  TrainConfig budget = tiny_config(data, base + "/budget", 1);
  budget.time_budget = 1e6;
  budget.lr_step_fraction = 0.6;
  budget.lr_step = 99;  // a placeholder until the count is known; epoch 1's lr does not depend on it
  train_fresh(fixed);
  train_fresh(budget);
  CHECK(read_file_bytes(budget.out + "/config.json") == read_file_bytes(fixed.out + "/config.json"));
  CHECK(read_file_bytes(budget.out + "/metrics.csv") == read_file_bytes(fixed.out + "/metrics.csv"));
  CHECK(read_file_bytes(budget.out + "/last.safetensors") == read_file_bytes(fixed.out + "/last.safetensors"));
  const TrainConfig back = load_config(budget.out + "/config.json");
  CHECK(back.epochs == 3);
  CHECK(back.lr_step == 2);
  CHECK(back.time_budget == 0.0);
}

// A budget smaller than one epoch: one epoch is trained, and config.json says 1.
TEST_CASE("train --time-budget: a budget shorter than an epoch trains one epoch") {
  const std::string data = tiny_dataset("budget_short"), base = temp_dir("train_budget_short");
  TrainConfig c = tiny_config(data, base + "/run", 1);
  c.time_budget = 1e-6;
  c.epochs = 50;
  train_fresh(c);
  CHECK(load_config(c.out + "/config.json").epochs == 1);
  CHECK(columns(c.out, "train_loss")[0].size() == 1);
}

TEST_CASE("--loss: weights parse by name, bad specs are refused, and format is the inverse") {
  const LossWeights w = parse_loss_weights("chamfer=1,quadric=0.5,l1=2");
  CHECK(w.chamfer == 1.0);
  CHECK(w.quadric == 0.5);
  CHECK(w.surface == 0.0);
  CHECK(w.l1 == 2.0);
  CHECK_THROWS_WITH(parse_loss_weights("chamfer=1,quadratic=2"), doctest::Contains("unknown term 'quadratic'"));
  CHECK_THROWS_WITH(parse_loss_weights("chamfer=-1"), doctest::Contains("not a number >= 0"));
  CHECK_THROWS_WITH(parse_loss_weights("chamfer"), doctest::Contains("is not name=weight"));
  CHECK_THROWS_WITH(parse_loss_weights("chamfer=0"), doctest::Contains("every weight is 0"));
  CHECK(format_loss_weights(parse_loss_weights("quadric=2,chamfer=1")) == "chamfer=1,quadric=2,surface=0,normal=0,l1=0");
}

}  // namespace qloss::test
