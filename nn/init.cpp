// init.cpp: the two initialisation schemes of init.h.
#include "nn/init.h"

#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss {

void init_parameters(Module& model, InitScheme scheme, Rng& rng) {
  for (auto& [name, m] : model.named_modules()) {
    m->reset_parameters(rng);
    if (scheme != InitScheme::Paper) continue;
    if (auto* conv = dynamic_cast<PointwiseConv*>(m)) {
      normal_fill(conv->weight, 0.0f, 0.02f, rng);
    } else if (auto* bn = dynamic_cast<BatchNorm*>(m)) {
      normal_fill(bn->weight, 1.0f, 0.02f, rng);
      std::fill(bn->bias.values().begin(), bn->bias.values().end(), 0.0f);
    }
  }
}

}  // namespace qloss
