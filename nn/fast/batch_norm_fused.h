// fast/batch_norm_fused.h: the fast tier's BatchNorm op (nn/fast/batch_norm_fused.cpp). Plain
// counterpart: batch_norm (nn/batchnorm.h).
#pragma once
#include "nn/batchnorm.h"

namespace qloss {

struct BnLayer;

// batch_norm with bn's state: statistics per shape then the shapes' tree, the ranks' sums of
// core/batch_comm.h when sharded, num_batches_tracked counted in training.
Tensor batch_norm_fused(BatchNorm& bn, const Tensor& x);
Tensor batch_norm_fused(const Tensor& x, const Tensor& weight, const Tensor& bias, const BnLayer& layer);

}  // namespace qloss
