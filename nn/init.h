// init.h: initialising a whole model, with PyTorch's defaults or the paper code's scheme.
//
//   Default: every module's reset_parameters() — Linear and convolutions kaiming-uniform
//            U(±1/sqrt(fan_in)) for weight and bias; BatchNorm weight 1, bias 0.
//   Paper:   as the quadric-loss code's weights_init: convolution weights N(0, 0.02); BatchNorm
//            weight N(1, 0.02), bias 0; convolution biases and Linear layers keep the defaults.
// Modules are visited in pre-order (state_dict order) drawing from one Rng, so a seed fixes the
// whole model.
#pragma once
#include "core/rng.h"
#include "nn/module.h"

namespace qloss {

enum class InitScheme { PyTorch, Paper };

void init_parameters(Module& model, InitScheme scheme, Rng& rng);

}  // namespace qloss
