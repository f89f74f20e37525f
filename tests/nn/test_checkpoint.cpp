// test_checkpoint.cpp: model + Adam state round trips, and refused files (truncated, bit-flipped,
// another model's) with messages that name the problem.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "nn/adam.h"
#include "nn/batchnorm.h"
#include "nn/checkpoint.h"
#include "nn/layers.h"
#include "tests/test_util.h"

namespace qloss::test {

struct Net : Module {
  Conv2d conv1;
  BatchNorm2d bn1;
  Linear fc;
  explicit Net(int64_t width) : conv1(3, width, false), bn1(width), fc(width, 2) {
    register_module("conv1", conv1);
    register_module("bn1", bn1);
    register_module("fc", fc);
  }
};

static void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// A trained-looking net, its optimiser after two steps, saved to dir/ck.safetensors.
static std::string save_example(const std::string& dir, Net& net, Adam& opt) {
  Rng rng(3, 0);
  init_parameters(net, InitScheme::Paper, rng);
  for (int step = 0; step < 2; ++step) {
    opt.zero_grad();
    for (Tensor& p : net.parameters()) std::fill_n(p.grad_data(), p.numel(), 0.01f * float(step + 1));
    opt.step();
  }
  net.bn1.num_batches_tracked = 17;
  const std::string path = dir + "/ck.safetensors";
  save_checkpoint(path, net, &opt, {{"epoch", "5"}});
  return path;
}

TEST_CASE("checkpoint: model and optimiser round trip") {
  const std::string dir = temp_dir("checkpoint_roundtrip");
  Net a(4), b(4);
  Adam oa(a.named_parameters()), ob(b.named_parameters());
  const std::string path = save_example(dir, a, oa);
  auto meta = load_checkpoint(path, b, &ob);
  CHECK(meta.at("epoch") == "5");
  CHECK(ob.steps == 2);
  for (size_t i = 0; i < a.parameters().size(); ++i) CHECK(a.parameters()[i].values() == b.parameters()[i].values());
  CHECK(a.bn1.running_var.values() == b.bn1.running_var.values());
  CHECK(b.bn1.num_batches_tracked == 17);
  for (size_t i = 0; i < oa.slots().size(); ++i) {
    CHECK(oa.slots()[i].exp_avg == ob.slots()[i].exp_avg);
    CHECK(oa.slots()[i].exp_avg_sq == ob.slots()[i].exp_avg_sq);
  }
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST_CASE("checkpoint: a model-only load ignores optimiser tensors, resuming needs them") {
  const std::string dir = temp_dir("checkpoint_model_only");
  Net a(4), b(4);
  Adam oa(a.named_parameters());
  const std::string path = save_example(dir, a, oa);
  load_checkpoint(path, b, nullptr);
  CHECK(a.fc.weight.values() == b.fc.weight.values());
  save_checkpoint(dir + "/model.safetensors", a, nullptr, {});
  Adam ob(b.named_parameters());
  CHECK_THROWS_WITH(load_checkpoint(dir + "/model.safetensors", b, &ob), doctest::Contains("no optimiser state"));
}

TEST_CASE("checkpoint: another model's file is refused, naming the tensor") {
  const std::string dir = temp_dir("checkpoint_mismatch");
  Net a(4), wide(5);
  Adam oa(a.named_parameters());
  const std::string path = save_example(dir, a, oa);
  const std::vector<float> before = wide.fc.weight.values();
  CHECK_THROWS_WITH(load_checkpoint(path, wide, nullptr),
                    doctest::Contains("tensor 'conv1.weight' has shape [4, 3, 1, 1], the model expects [5, 3, 1, 1]"));
  CHECK(wide.fc.weight.values() == before);  // nothing was copied
  Linear other(4, 2);
  CHECK_THROWS_WITH(load_checkpoint(path, other, nullptr), doctest::Contains("no tensor 'weight'"));
}

TEST_CASE("checkpoint: every truncation and a flipped bit anywhere are refused") {
  const std::string dir = temp_dir("checkpoint_corrupt");
  Net a(2), b(2);
  Adam oa(a.named_parameters());
  const std::string bytes = bytes_of(save_example(dir, a, oa));
  const std::string bad = dir + "/bad.safetensors";
  for (size_t n = 0; n < bytes.size(); n += 7) {
    write_bytes(bad, bytes.substr(0, n));
    CHECK_THROWS_AS(load_checkpoint(bad, b, nullptr), Error);
  }
  for (size_t bit = 0; bit < bytes.size() * 8; bit += 13) {
    std::string flipped = bytes;
    flipped[bit / 8] = char(flipped[bit / 8] ^ (1 << (bit % 8)));
    write_bytes(bad, flipped);
    CHECK_THROWS_AS(load_checkpoint(bad, b, nullptr), Error);
  }
  CHECK_THROWS_WITH(load_checkpoint(dir + "/missing.safetensors", b, nullptr), doctest::Contains("missing.safetensors"));
}

}  // namespace qloss::test
