// module.h: the base of every layer and model — named parameters, buffers and children, as
// torch.nn.Module, so that state names match PyTorch's state_dict (e.g. "encoder.0.bn1.running_mean").
//
// A Module owns its tensors as members and registers them once in its constructor; the registry
// holds handles to the same storage. Modules are neither copied nor moved (the registry points at
// members), so models are built in place (e.g. held by std::unique_ptr).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "core/tensor.h"

namespace qloss {

// One entry of a state_dict: a float tensor (parameter or buffer) or an int64 counter.
struct StateEntry {
  std::string name;
  Tensor tensor;             // defined for parameters and buffers
  int64_t* counter = nullptr;  // set for counters
};

class Module {
 public:
  Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;
  virtual ~Module() = default;

  // Full names, pre-order like PyTorch: own entries first, then each child's under "child.".
  std::vector<std::pair<std::string, Tensor>> named_parameters() const;
  std::vector<std::pair<std::string, Tensor>> named_buffers() const;
  std::vector<std::pair<std::string, Module*>> named_modules() const;   // this module first, as ""
  // Everything PyTorch's state_dict() holds, in its order: per module (pre-order) its parameters,
  // then its buffers, then its counters (num_batches_tracked is BatchNorm's last buffer).
  std::vector<StateEntry> state_dict() const;
  std::vector<Tensor> parameters() const;
  int64_t parameter_count() const;

  void train(bool on = true);  // recursively; BatchNorm switches between batch and running statistics
  void eval() { train(false); }
  bool is_training() const { return training_; }
  void zero_grad();

  // PyTorch's default initialisation of this module's own parameters (not its children's).
  virtual void reset_parameters(Rng&) {}

 protected:
  Tensor register_parameter(const std::string& name, Tensor t);  // sets requires_grad
  Tensor register_buffer(const std::string& name, Tensor t);
  void register_counter(const std::string& name, int64_t* counter);
  void register_module(const std::string& name, Module& child);

 private:
  template <class T>
  void collect(const std::string& prefix, std::vector<std::pair<std::string, T>>& out,
               std::vector<std::pair<std::string, T>> Module::*own) const;

  std::vector<std::pair<std::string, Tensor>> parameters_, buffers_;
  std::vector<std::pair<std::string, int64_t*>> counters_;
  std::vector<std::pair<std::string, Module*>> children_;
  bool training_ = true;
};

}  // namespace qloss
