// module.cpp: registration and the recursive walks of Module.
#include "nn/module.h"

#include "core/error.h"

namespace qloss {

Tensor Module::register_parameter(const std::string& name, Tensor t) {
  t.set_requires_grad(true);
  parameters_.push_back({name, t});
  return t;
}

Tensor Module::register_buffer(const std::string& name, Tensor t) {
  buffers_.push_back({name, t});
  return t;
}

void Module::register_counter(const std::string& name, int64_t* counter) { counters_.push_back({name, counter}); }

void Module::register_module(const std::string& name, Module& child) { children_.push_back({name, &child}); }

template <class T>
void Module::collect(const std::string& prefix, std::vector<std::pair<std::string, T>>& out,
                     std::vector<std::pair<std::string, T>> Module::*own) const {
  for (const auto& [name, value] : this->*own) out.push_back({prefix + name, value});
  for (const auto& [name, child] : children_) child->collect(prefix + name + ".", out, own);
}

std::vector<std::pair<std::string, Tensor>> Module::named_parameters() const {
  std::vector<std::pair<std::string, Tensor>> out;
  collect("", out, &Module::parameters_);
  return out;
}

std::vector<std::pair<std::string, Tensor>> Module::named_buffers() const {
  std::vector<std::pair<std::string, Tensor>> out;
  collect("", out, &Module::buffers_);
  return out;
}

std::vector<std::pair<std::string, Module*>> Module::named_modules() const {
  std::vector<std::pair<std::string, Module*>> out{{"", const_cast<Module*>(this)}};
  for (const auto& [name, child] : children_)
    for (const auto& [sub, m] : child->named_modules()) out.push_back({sub.empty() ? name : name + "." + sub, m});
  return out;
}

std::vector<StateEntry> Module::state_dict() const {
  std::vector<StateEntry> out;
  for (const auto& [prefix, m] : named_modules()) {
    const std::string p = prefix.empty() ? "" : prefix + ".";
    for (const auto& [name, t] : m->parameters_) out.push_back({p + name, t, nullptr});
    for (const auto& [name, t] : m->buffers_) out.push_back({p + name, t, nullptr});
    for (const auto& [name, c] : m->counters_) out.push_back({p + name, Tensor(), c});
  }
  return out;
}

std::vector<Tensor> Module::parameters() const {
  std::vector<Tensor> out;
  for (auto& [name, t] : named_parameters()) out.push_back(t);
  return out;
}

int64_t Module::parameter_count() const {
  int64_t n = 0;
  for (const Tensor& t : parameters()) n += t.numel();
  return n;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& [name, child] : children_) child->train(on);
}

void Module::zero_grad() {
  for (Tensor& t : parameters()) t.zero_grad();
}

}  // namespace qloss
