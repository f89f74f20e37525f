// test_tiers.cpp: the plain tier and the fast tier (core/kernels.h) compute one model.
//
// From the same weights, data, uv and k-NN graphs, one training step of the lite preset (B = 8,
// N = 300) and of the paper preset (B = 4, N = 200) in each tier, and 20 lite steps. What "the
// same" can mean here was measured first, by running the fast tier against itself on inputs one
// float step apart (every coordinate nextafter'd up), in the same test:
//   * The forward is continuous but not well conditioned: at B = 2 a 1-ulp input change moves the
//     reconstruction by 4e-4 (lite) to 1e-3 (paper) of its size — the latent's BatchNorm over two
//     values per channel normalises their difference, which cancels — so the tests use B = 8 and
//     4, where it moves by 1e-5 and 4e-5. The tiers then agree within 1e-4 (output, loss terms).
//   * The gradient is not continuous: a max over neighbours or points, a ReLU or a Chamfer
//     correspondence whose two candidates are within rounding of each other routes a gradient to
//     either; the 1-ulp input alone moves a few tensors by 1e-2 to 1 (the head's BN bias, whose
//     exact gradient is ~0: the latent's BN cancels any shift before it). So: the median tensor
//     within 1e-4, and every tensor within max(5 %, twice the 1-ulp input's difference).
//   * Adam's first step is lr · g / (|g| + eps), ±lr for any |g| ≫ eps: an element whose gradient
//     is near 0 moves by ±lr on rounding's sign. So: at most 1 % of all parameter elements (or
//     twice the 1-ulp input's share) differ by more than 1e-5 of their tensor's largest value.
//   * Over 20 steps those differences grow (Adam, BatchNorm): the fast tier on 1-ulp-apart inputs
//     ends ~6 % apart in loss. So: the tiers within max(1 %, twice that) at every step.
// A mutation of a fused backward (docs/READING.md says which was tried) fails these checks.
//
// k-NN ties: after the first EdgeConv layer the two tiers' features differ by rounding, so a
// point whose k-th and (k+1)-th neighbours are nearly equidistant could take either. The tests
// avoid that by giving the plain tier the fast tier's graphs (nn/fast/knn_fast.h, KnnTape: recorded in the
// fast run, replayed in the others); tests/nn/test_model.cpp checks the plain k-NN itself against
// the fast one.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/kernels.h"
#include "nn/fast/knn_fast.h"
#include "nn/knn.h"
#include "nn/layers.h"
#include "tools/bench_step.h"
#include "tools/train/train_step.h"

namespace qloss::test {

// ||a − b||∞ / ||a||∞ (0 when both are zero).
static double relative(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  double diff = 0.0, scale = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(double(a[i]) - double(b[i])));
    scale = std::max(scale, std::abs(double(a[i])));
  }
  return scale > 0.0 ? diff / scale : diff;
}

struct StepResult {
  std::vector<float> output;
  std::map<std::string, double> terms;
  std::map<std::string, std::vector<float>> grads, after_adam;
};

static std::unique_ptr<AutoEncoder> fresh_model(const ModelConfig& c) {
  auto model = std::make_unique<AutoEncoder>(c);
  Rng init(3, 1);
  init_parameters(*model, InitScheme::Paper, init);
  model->train();
  return model;
}

// One step in `tier`: forward, loss, the plain backward keeping every gradient; then, on a fresh
// copy of the same model, the tier's own train_step with Adam. The tape holds the k-NN graphs.
static StepResult one_step(Kernels tier, const ModelConfig& c, const LossTargets& batch, KnnTape& tape) {
  KernelsScope scope(tier);
  const LossWeights weights{1.0, 1.0};  // chamfer + quadric
  StepResult r;
  {
    const auto model = fresh_model(c);
    Rng uv(7, 2);
    tape.rewind_if_recorded();
    const Tensor Y = model->forward(batch.points, &uv);
    const LossValues v = combined_loss(Y, batch, weights, Reduction::PaperSum);
    for (const auto& [name, value] : v.terms) r.terms[name] = value;
    r.output = Y.values();
    const_cast<Tensor&>(v.total).backward();
    for (auto& [name, p] : model->named_parameters()) r.grads[name] = std::vector<float>(p.grad_data(), p.grad_data() + p.numel());
  }
  const auto model = fresh_model(c);
  Adam opt(model->named_parameters(), AdamOptions{1e-3, 0.9, 0.999, 1e-8, 0.0});
  Rng uv(7, 2);
  tape.rewind_if_recorded();
  train_step(*model, opt, batch, uv, StepLoss{.weights = weights});
  for (auto& [name, p] : model->named_parameters()) r.after_adam[name] = p.values();
  return r;
}

// A bias that a BatchNorm in training mode follows — decoder.<p>.conv1..conv3, encoder.1 (Linear
// → BN) — cannot change the output (BN subtracts the batch mean), so its exact gradient is 0 and
// either tier's is rounding noise (|g| ~ 1e-7 where the weights' are ~1e-1); Adam's first step
// moves it by ±lr whatever the noise's sign. Those are checked for being noise, not for agreeing.
static bool before_batch_norm(const std::string& name) {
  const bool decoder_hidden = name.rfind("decoder.", 0) == 0 && (name.find(".conv1.bias") != std::string::npos ||
                                                                   name.find(".conv2.bias") != std::string::npos ||
                                                                   name.find(".conv3.bias") != std::string::npos);
  return decoder_hidden || name == "encoder.1.bias";
}

// Each tensor's difference between two runs, ||a − b||∞ / ||a||∞, by name ("output", the loss
// terms by name, "grad <param>", "param <param>").
static std::map<std::string, double> differences(const StepResult& a, const StepResult& b) {
  std::map<std::string, double> d;
  d["output"] = relative(a.output, b.output);
  for (const auto& [name, value] : a.terms) d["loss " + name] = std::abs(value - b.terms.at(name)) / std::abs(value);
  for (const auto& [name, g] : a.grads)
    if (!before_batch_norm(name)) d["grad " + name] = relative(g, b.grads.at(name));
  for (const auto& [name, p] : a.after_adam)
    if (!before_batch_norm(name)) d["param " + name] = relative(p, b.after_adam.at(name));
  return d;
}

// Of every parameter element, the share whose values after Adam's first step differ by more than
// 1e-5 of their tensor's largest value.
static double moved_apart(const StepResult& a, const StepResult& b) {
  double apart = 0.0, all = 0.0;
  for (const auto& [name, p] : a.after_adam) {
    if (before_batch_norm(name)) continue;
    const std::vector<float>& q = b.after_adam.at(name);
    double scale = 0.0;
    for (float v : p) scale = std::max(scale, double(std::abs(v)));
    for (size_t i = 0; i < p.size(); ++i) apart += std::abs(double(p[i]) - double(q[i])) > 1e-5 * scale;
    all += double(p.size());
  }
  return apart / all;
}

static void same_step(const ModelConfig& c, int64_t B, int64_t N) {
  const BenchInput in = bench_input("", B, N, 11);
  LossTargets nudged = in.batches[0];  // every input coordinate one float step up
  nudged.points = Tensor::from(in.batches[0].points.shape(), in.batches[0].points.values());
  for (float& v : nudged.points.values()) v = std::nextafter(v, 2.0f);
  KnnTape tape;  // the fast run records its graphs, the other runs replay them
  const StepResult fast = one_step(Kernels::fast, c, in.batches[0], tape);
  const StepResult plain = one_step(Kernels::plain, c, in.batches[0], tape);
  const StepResult noise = one_step(Kernels::fast, c, nudged, tape);
  const std::map<std::string, double> tiers = differences(fast, plain), floor = differences(fast, noise);
  double worst_forward = 0.0, worst_grad = 0.0, worst_grad_noise = 0.0;
  std::vector<double> grads;
  std::string worst_at, beyond;
  for (const auto& [name, e] : tiers) {
    if (name == "output" || name.rfind("loss ", 0) == 0) worst_forward = std::max(worst_forward, e);
    if (name.rfind("grad ", 0) != 0) continue;
    grads.push_back(e);
    worst_grad_noise = std::max(worst_grad_noise, floor.at(name));
    if (e > worst_grad) worst_grad = e, worst_at = name;
    if (e > std::max(0.05, 2.0 * floor.at(name))) beyond += " " + name;
  }
  std::sort(grads.begin(), grads.end());
  const double median_grad = grads[grads.size() / 2];
  const double apart = moved_apart(fast, plain), apart_noise = moved_apart(fast, noise);
  MESSAGE(c.preset, " B=", B, " N=", N, ": output and loss terms ", worst_forward, " apart (1-ulp input: ",
          std::max(floor.at("output"), floor.at("loss chamfer")), "); gradients: median tensor ", median_grad,
          ", worst ", worst_grad, " (", worst_at, "; 1-ulp input: worst ", worst_grad_noise,
          "); after Adam, parameters apart: ", apart, " (1-ulp input: ", apart_noise, ")");
  CHECK(worst_forward <= 1e-4);
  CHECK(median_grad <= 1e-4);
  CHECK_MESSAGE(beyond.empty(), "gradients further apart than max(0.05, twice the 1-ulp input's):", beyond);
  CHECK(apart <= std::max(0.01, 2.0 * apart_noise));
}

TEST_CASE("tiers: one lite step (B 8, N 300) — outputs, loss terms, gradients and Adam's update agree") {
  ModelConfig c = model_preset("lite");
  c.points = 300;
  same_step(c, 8, 300);
}

TEST_CASE("tiers: one paper step (B 4, N 200) — outputs, loss terms, gradients and Adam's update agree") {
  ModelConfig c = model_preset("paper");
  c.points = 200;
  same_step(c, 4, 200);
}

// 20 steps of `tier` on the two batches of `in` (alternating); the losses.
static std::vector<double> twenty_steps(Kernels tier, const ModelConfig& c, const BenchInput& in, KnnTape& tape) {
  KernelsScope scope(tier);
  tape.rewind_if_recorded();
  const auto model = fresh_model(c);
  Adam opt(model->named_parameters(), AdamOptions{1e-3, 0.9, 0.999, 1e-8, 0.0});
  std::vector<double> losses;
  for (int step = 0; step < 20; ++step) {
    Rng uv = Rng(0, 4).split(uint64_t(step));
    losses.push_back(train_step(*model, opt, in.batches[size_t(step % 2)], uv, StepLoss{.weights = LossWeights{1.0, 1.0}})
                         .total.item());
  }
  return losses;
}

static double worst_apart(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (size_t s = 0; s < a.size(); ++s) worst = std::max(worst, std::abs(a[s] - b[s]) / a[s]);
  return worst;
}

TEST_CASE("tiers: 20 lite steps (B 8, N 300) — the two tiers' losses agree within 1 % at every step") {
  ModelConfig c = model_preset("lite");
  c.points = 300;
  const BenchInput in = bench_input("", 8, 300, 12);
  BenchInput nudged = in;
  for (LossTargets& t : nudged.batches) {
    t.points = Tensor::from(t.points.shape(), t.points.values());
    for (float& v : t.points.values()) v = std::nextafter(v, 2.0f);
  }
  KnnTape tape;
  const std::vector<double> fast = twenty_steps(Kernels::fast, c, in, tape);
  const std::vector<double> plain = twenty_steps(Kernels::plain, c, in, tape);
  const std::vector<double> noise = twenty_steps(Kernels::fast, c, nudged, tape);
  const double worst = worst_apart(fast, plain), worst_noise = worst_apart(fast, noise);
  MESSAGE("20 lite steps: loss ", fast.front(), " -> ", fast.back(), " (fast), ", plain.back(),
          " (plain); worst relative difference at a step ", worst, " (the fast tier on 1-ulp-apart inputs: ",
          worst_noise, ")");
  CHECK(fast.back() < 0.9 * fast.front());  // it trains
  CHECK(worst <= std::max(0.01, 2.0 * worst_noise));
}

}  // namespace qloss::test
