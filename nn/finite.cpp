// finite.cpp: scans for NaN and Inf (see finite.h).
#include "nn/finite.h"

#include <unordered_set>

#include "core/error.h"

namespace qloss {

int64_t first_non_finite(const float* data, int64_t n) {
  for (int64_t i = 0; i < n; ++i)
    if (non_finite_bit(data[i])) return i;
  return -1;
}

static void check(const char* what, const std::string& name, const float* data, int64_t n, const std::string& where) {
  const int64_t i = first_non_finite(data, n);
  QLOSS_CHECK(i < 0, where, ": ", what, " '", name, "' is ", data[i], " at element ", i,
              " — training stopped; the last checkpoint is the last good state");
}

void check_finite_gradient(const Adam::Slot& s, const std::string& where) {
  if (s.param.has_grad()) check("the gradient of parameter", s.name, s.param.grad().data(), s.param.numel(), where);
}

void check_finite_buffers(const Module& model, const std::string& where) {
  std::unordered_set<const TensorImpl*> params;
  for (const auto& [name, p] : model.named_parameters()) params.insert(p.impl());
  for (const StateEntry& e : model.state_dict())
    if (!e.counter && !params.count(e.tensor.impl())) check("buffer", e.name, e.tensor.data(), e.tensor.numel(), where);
}

void check_finite_state(const Module& model, const std::string& where) {
  for (const StateEntry& e : model.state_dict())
    if (!e.counter) check("parameter or buffer", e.name, e.tensor.data(), e.tensor.numel(), where);
}

}  // namespace qloss
