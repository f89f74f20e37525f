// l1.cpp: the L1 loss, composed from core ops.
#include "losses/compare/l1.h"

#include "core/error.h"
#include "core/ops.h"

namespace qloss {

Tensor l1_loss(const Tensor& S, const Tensor& X, Reduction reduction) {
  QLOSS_CHECK(S.rank() == 3 && S.size(2) == 3, "l1 loss: points of shape ", S.shape().str(), ", expected [B, N, 3]");
  check_point_tensor(X, S.size(0), S.size(1), 3, "l1 loss: input vertices");
  return reduce_points(sum(abs(sub(X, S)), 2), reduction);
}

}  // namespace qloss
