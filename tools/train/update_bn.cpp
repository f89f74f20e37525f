// update_bn.cpp: see update_bn.h.
#include "tools/train/update_bn.h"

#include <algorithm>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "nn/batchnorm.h"

namespace qloss {

void update_bn_statistics(Module& model, int64_t batches, const std::function<void(int64_t)>& forward) {
  QLOSS_CHECK(batches >= 1, "update_bn_statistics: needs at least one batch");
  struct Saved {
    BatchNorm* bn;
    float momentum;
    int64_t tracked;
  };
  std::vector<Saved> saved;
  for (auto& [name, m] : model.named_modules())
    if (auto* bn = dynamic_cast<BatchNorm*>(m)) {
      saved.push_back({bn, bn->momentum, bn->num_batches_tracked});
      std::fill(bn->running_mean.values().begin(), bn->running_mean.values().end(), 0.0f);  // as PyTorch resets; the first
      std::fill(bn->running_var.values().begin(), bn->running_var.values().end(), 1.0f);  // pass has momentum 1 anyway
    }
  const bool was_training = model.is_training();
  model.train();
  {
    NoGradGuard no_grad;
    for (int64_t t = 0; t < batches; ++t) {
      for (Saved& s : saved) s.bn->momentum = float(1.0 / double(t + 1));
      forward(t);
    }
  }
  for (Saved& s : saved) {
    s.bn->momentum = s.momentum;
    s.bn->num_batches_tracked = s.tracked;
  }
  model.train(was_training);
}

}  // namespace qloss
