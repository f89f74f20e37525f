// targets.cpp: the reduction and the shape checks shared by the losses.
#include "losses/targets.h"

#include "core/error.h"
#include "core/ops.h"

namespace qloss {

Tensor reduce_points(const Tensor& errors, Reduction r) {
  return batch_mean(errors, r == Reduction::Mean ? double(errors.numel() / errors.size(0)) : 1.0);
}

void check_point_tensor(const Tensor& t, int64_t B, int64_t N, int64_t C, const char* what) {
  QLOSS_CHECK(t.defined(), what, " is missing");
  QLOSS_CHECK(t.rank() == 3 && (B < 0 || t.size(0) == B) && t.size(1) == N && t.size(2) == C, what, " has shape ",
              t.shape().str(), ", expected [", B < 0 ? std::string("B") : std::to_string(B), ", ", N, ", ", C, "]");
  QLOSS_CHECK(t.size(0) > 0 && N > 0, what, " is empty (shape ", t.shape().str(), ")");
}

}  // namespace qloss
