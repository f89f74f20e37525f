// checkpoint.cpp: state_dict <-> safetensors, with strict name, shape and dtype checks.
#include "nn/checkpoint.h"

#include <algorithm>

#include "core/error.h"

namespace qloss {

static const std::string kOptimizer = "optimizer.";

void save_checkpoint(const std::string& path, const Module& model, const Adam* optimizer,
                     const std::map<std::string, std::string>& metadata) {
  std::vector<ArrayView> views;
  auto add_f32 = [&](const std::string& name, const Shape& s, const float* data) {
    views.push_back({name, "F32", s.vec(), data});
  };
  for (const StateEntry& e : model.state_dict()) {
    if (e.counter)
      views.push_back({e.name, "I64", {}, e.counter});
    else
      add_f32(e.name, e.tensor.shape(), e.tensor.data());
  }
  std::map<std::string, std::string> meta = metadata;
  meta["format"] = "qloss-checkpoint-1";
  if (optimizer) {
    for (const Adam::Slot& s : optimizer->slots()) {
      add_f32(kOptimizer + "exp_avg." + s.name, s.param.shape(), s.exp_avg.data());
      add_f32(kOptimizer + "exp_avg_sq." + s.name, s.param.shape(), s.exp_avg_sq.data());
    }
    meta["optimizer.steps"] = std::to_string(optimizer->steps);
  }
  save_safetensors(path, views, meta);
}

// The file's array `name`, checked against the expected dtype and shape.
static const Array& expect(const SafetensorsFile& f, const std::string& path, const std::string& name,
                           const std::string& dtype, const Shape& shape) {
  auto it = f.arrays.find(name);
  QLOSS_CHECK(it != f.arrays.end(), path, ": checkpoint has no tensor '", name, "' (is it from another model?)");
  const Array& a = it->second;
  QLOSS_CHECK(a.dtype == dtype, path, ": tensor '", name, "' has dtype ", a.dtype, ", expected ", dtype);
  QLOSS_CHECK(Shape(a.shape) == shape, path, ": tensor '", name, "' has shape ", Shape(a.shape).str(),
              ", the model expects ", shape.str());
  return a;
}

std::map<std::string, std::string> load_checkpoint(const std::string& path, Module& model, Adam* optimizer) {
  return load_checkpoint(load_safetensors(path), path, model, optimizer);
}

// Every check runs before anything is copied, so a refused file leaves the model untouched.
std::map<std::string, std::string> load_checkpoint(const SafetensorsFile& f, const std::string& path,
                                                   Module& model, Adam* optimizer) {
  std::vector<std::string> known;
  std::vector<std::pair<const Array*, Tensor>> tensors;
  std::vector<std::pair<const Array*, int64_t*>> counters;
  for (const StateEntry& e : model.state_dict()) {
    if (e.counter)
      counters.push_back({&expect(f, path, e.name, "I64", Shape{}), e.counter});
    else
      tensors.push_back({&expect(f, path, e.name, "F32", e.tensor.shape()), e.tensor});
    known.push_back(e.name);
  }
  for (auto& [name, a] : f.arrays) {
    const bool ours = std::find(known.begin(), known.end(), name) != known.end();
    QLOSS_CHECK(ours || name.rfind(kOptimizer, 0) == 0, path, ": checkpoint has tensor '", name,
                "' that the model does not have (is it from another model?)");
  }
  std::vector<std::pair<const Array*, const Array*>> moments;
  int64_t steps = 0;
  if (optimizer) {
    auto it = f.metadata.find("optimizer.steps");
    QLOSS_CHECK(it != f.metadata.end(), path, ": checkpoint has no optimiser state (a model-only file?)");
    try {
      size_t used = 0;
      steps = std::stoll(it->second, &used);
      QLOSS_CHECK(used == it->second.size() && steps >= 0, "");
    } catch (const std::exception&) {
      fail(path, ": metadata optimizer.steps = '", it->second, "' is not a count");
    }
    for (const Adam::Slot& s : optimizer->slots())
      moments.push_back({&expect(f, path, kOptimizer + "exp_avg." + s.name, "F32", s.param.shape()),
                         &expect(f, path, kOptimizer + "exp_avg_sq." + s.name, "F32", s.param.shape())});
  }
  for (auto& [a, t] : tensors) std::copy(a->f32.begin(), a->f32.end(), t.data());
  for (auto& [a, c] : counters) *c = a->i64[0];
  if (optimizer) {
    optimizer->steps = steps;
    for (size_t i = 0; i < moments.size(); ++i) {
      optimizer->slots()[i].exp_avg = moments[i].first->f32;
      optimizer->slots()[i].exp_avg_sq = moments[i].second->f32;
    }
  }
  return f.metadata;
}

}  // namespace qloss
