// finite.h: the numerical-fault checks of a training step. A NaN or Inf in a gradient, a parameter
// or a buffer (BatchNorm's running statistics) throws at once, naming the step and the tensor, so
// a poisoned model never reaches a checkpoint: the last one written stays the last good state.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>

#include "nn/adam.h"
#include "nn/module.h"

namespace qloss {

// 1 when v is NaN or ±Inf — its exponent bits are all ones — else 0; branch-free, so a loop that
// ORs it over a block vectorises (Adam's update). The one NaN test of qloss.
inline uint32_t non_finite_bit(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return uint32_t((bits & 0x7f800000u) == 0x7f800000u);
}

// The index of the first NaN or Inf among data[0 .. n), or -1 when all are finite.
int64_t first_non_finite(const float* data, int64_t n);

// One optimiser slot's gradient (nothing when it has none). `where` names the step in the
// message ("epoch 3, batch 7").
void check_finite_gradient(const Adam::Slot& slot, const std::string& where);

// The buffers of the model's state_dict (BatchNorm running statistics), not its parameters.
void check_finite_buffers(const Module& model, const std::string& where);

// Every float tensor of the model's state_dict: parameters and buffers.
void check_finite_state(const Module& model, const std::string& where);

}  // namespace qloss
