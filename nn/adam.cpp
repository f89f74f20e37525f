// adam.cpp: Adam's update, parallel over elements (each element is independent).
#include "nn/adam.h"

#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "nn/finite.h"

namespace qloss {

Adam::Adam(std::vector<std::pair<std::string, Tensor>> params, AdamOptions opts) : options(opts) {
  QLOSS_CHECK(opts.lr > 0.0, "Adam: learning rate must be > 0, got ", opts.lr);
  QLOSS_CHECK(opts.beta1 >= 0.0 && opts.beta1 < 1.0 && opts.beta2 >= 0.0 && opts.beta2 < 1.0,
              "Adam: betas must be in [0, 1), got ", opts.beta1, ", ", opts.beta2);
  QLOSS_CHECK(opts.eps >= 0.0 && opts.weight_decay >= 0.0, "Adam: eps and weight decay must be >= 0");
  for (auto& [name, p] : params) {
    const size_t n = size_t(p.numel());
    index_[p.impl()] = int64_t(slots_.size());
    slots_.push_back({name, p, std::vector<float>(n, 0.0f), std::vector<float>(n, 0.0f)});
  }
}

void Adam::begin_step() { ++steps; }

namespace {

struct AdamConsts {
  float b1, b2, one_b1, one_b2, wd, eps, neg_step, bc2s;
};

// One chunk of the update; returns nonzero when a gradient or an updated parameter is NaN or ±Inf
// (non_finite_bit, finite.h). Straight-line and restrict-qualified so that the compiler vectorises it;
// the operations and their order are those of the formula in adam.h, so every lane rounds exactly
// as the scalar loop would (no contraction: the build is ISO C++, -ffp-contract=off).
template <bool kDecay>
uint32_t adam_chunk(float* __restrict p, float* __restrict m, float* __restrict v, const float* __restrict g,
                    int64_t n, const AdamConsts c) {
  uint32_t flag = 0;
  for (int64_t i = 0; i < n; ++i) {
    const float gi = kDecay ? g[i] + c.wd * p[i] : g[i];
    const float mi = m[i] * c.b1 + c.one_b1 * gi;
    const float vi = v[i] * c.b2 + c.one_b2 * gi * gi;
    const float denom = std::sqrt(vi) / c.bc2s + c.eps;
    const float pi = p[i] + c.neg_step * mi / denom;
    m[i] = mi, v[i] = vi, p[i] = pi;
    flag |= non_finite_bit(g[i]) | non_finite_bit(pi);
  }
  return flag;
}

}  // namespace

bool Adam::update(size_t slot) {
  Slot& s = slots_[slot];
  if (!s.param.has_grad()) return true;
  const double bc1 = 1.0 - std::pow(options.beta1, double(steps));
  const double bc2_sqrt = std::sqrt(1.0 - std::pow(options.beta2, double(steps)));
  const AdamConsts c{float(options.beta1),         float(options.beta2),          float(1.0 - options.beta1),
                     float(1.0 - options.beta2),   float(options.weight_decay),   float(options.eps),
                     float(-(options.lr / bc1)),   float(bc2_sqrt)};
  float *p = s.param.data(), *m = s.exp_avg.data(), *v = s.exp_avg_sq.data();
  const float* g = s.param.grad().data();
  constexpr int64_t kGrain = 1 << 14;
  std::vector<uint8_t> bad(size_t(chunk_count(s.param.numel(), kGrain)), 0);
  parallel_for(s.param.numel(), kGrain, [&](int64_t b, int64_t e) {
    const uint32_t flag = c.wd != 0.0f ? adam_chunk<true>(p + b, m + b, v + b, g + b, e - b, c)
                                       : adam_chunk<false>(p + b, m + b, v + b, g + b, e - b, c);
    bad[size_t(b / kGrain)] = uint8_t(flag);
  });
  for (uint8_t f : bad)
    if (f) return false;
  return true;
}

void Adam::step() {
  begin_step();
  for (size_t i = 0; i < slots_.size(); ++i) update(i);
}

int64_t Adam::slot_of(const TensorImpl* param) const {
  auto it = index_.find(param);
  return it == index_.end() ? -1 : it->second;
}

void Adam::zero_grad() {
  for (Slot& s : slots_) s.param.zero_grad();
}

double step_lr(double base_lr, int64_t epoch, int64_t step_size, double gamma) {
  QLOSS_CHECK(step_size > 0, "StepLR: step size must be > 0, got ", step_size);
  return base_lr * std::pow(gamma, double(epoch / step_size));
}

}  // namespace qloss
