// train_step.cpp: the training step — forward, loss, backward, update — and its two update forms.
#include "tools/train/train_step.h"

#include <cmath>
#include <vector>

#include "core/autograd.h"
#include "core/error.h"
#include "core/ops.h"
#include "core/profile.h"
#include "nn/finite.h"

namespace qloss {
namespace {

// Adam's update of one slot, its finiteness checks and the --inject-nan faults; then the slot's
// gradient is dropped. Shared by both update forms, so they run the same arithmetic.
void update_slot(AutoEncoder& model, Adam& opt, size_t slot, const std::string& where, InjectNan inject) {
  StageTimer optimiser("optimiser");
  Adam::Slot& s = opt.slots()[slot];
  if (inject == InjectNan::Grad && slot == 0) s.param.grad_data()[0] = NAN;
  bool finite = opt.update(slot);  // false: a NaN or Inf in the gradient or the new value
  if (inject == InjectNan::Param && slot == 0) s.param.data()[0] = NAN, finite = false;  // as if Adam made it
  if (!finite) {  // name the tensor and the element, and stop
    check_finite_gradient(s, where);
    check_finite_state(model, where);
  }
  s.param.zero_grad();
}

// The slots whose gradients are complete, in the order the backward sweep completed them, and what
// happens to them: with one process each is updated at once; sharded (data-parallel), they wait in
// a bucket of up to kBucketValues gradient values, which is summed across the ranks in one call
// (the gradients packed in slot order; the "communication" stage), and then its slots are updated
// in that order. A sum's values do not depend on how the buckets cut the model (each value is added
// in rank order), so the bucket size changes only how many calls a step makes — one per parameter
// without buckets, a latency each — and how many gradients wait at once (4 MB of them).
class CompletedSlots {
 public:
  static constexpr int64_t kBucketValues = int64_t(1) << 20;

  CompletedSlots(AutoEncoder& model, Adam& opt, const std::string& where, InjectNan inject, bool sharded)
      : model_(model), opt_(opt), where_(where), inject_(inject), sharded_(sharded) {}

  void add(size_t slot) {
    if (!sharded_) return update_slot(model_, opt_, slot, where_, inject_);
    const int64_t n = opt_.slots()[slot].param.numel();
    if (values_ > 0 && values_ + n > kBucketValues) flush();
    bucket_.push_back(slot);
    values_ += n;
  }

  // Sums and updates the waiting slots (sharded); at the end of the backward sweep, and before a
  // bucket would overflow.
  void flush() {
    if (bucket_.empty()) return;
    {
      StageTimer communication("communication");
      packed_.resize(size_t(values_));
      int64_t at = 0;
      for (size_t slot : bucket_) {
        Tensor& p = opt_.slots()[slot].param;
        const float* g = p.grad_data();
        std::copy(g, g + p.numel(), packed_.begin() + at);
        at += p.numel();
      }
      batch_comm().sum(packed_.data(), values_);
      at = 0;
      for (size_t slot : bucket_) {
        Tensor& p = opt_.slots()[slot].param;
        std::copy(packed_.begin() + at, packed_.begin() + at + p.numel(), p.grad_data());
        at += p.numel();
      }
    }
    for (size_t slot : bucket_) update_slot(model_, opt_, slot, where_, inject_);
    bucket_.clear();
    values_ = 0;
  }

 private:
  AutoEncoder& model_;
  Adam& opt_;
  const std::string& where_;
  InjectNan inject_;
  bool sharded_;
  std::vector<size_t> bucket_;
  int64_t values_ = 0;
  std::vector<float> packed_;
};

// checked_loss, timed as the step's "loss" stage; --inject-nan loss plants its NaN in Y first.
LossValues loss_step(Tensor Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                     const std::string& where, std::optional<Reduction> l1_reduction, InjectNan inject) {
  if (inject == InjectNan::Loss) Y.data()[0] = NAN;
  StageTimer timer("loss");
  return checked_loss(Y, t, weights, reduction, where, l1_reduction);
}

// Backward of the loss. With Update::InBackward, Adam runs from the reverse sweep's leaf hook
// (backward(root, hook), core/autograd.h): each parameter's gradient is checked, used and freed as
// soon as it is complete (sharded: as soon as its bucket is summed across the ranks), so the
// gradients of the whole model never exist at once. With Update::AfterBackward it is a plain
// backward(), every gradient kept for update().
void backward_step(AutoEncoder& model, Adam& opt, Tensor loss, Update update, const std::string& where,
                   InjectNan inject, bool sharded) {
  StageTimer timer("backward");
  opt.zero_grad();
  opt.begin_step();
  if (update == Update::AfterBackward) return loss.backward();
  CompletedSlots completed(model, opt, where, inject, sharded);
  backward(loss, [&](TensorImpl& leaf) {
    const int64_t slot = opt.slot_of(&leaf);
    if (slot >= 0) completed.add(size_t(slot));
  });
  completed.flush();
}

// The update: Adam over every slot in order (Update::AfterBackward; with InBackward it already
// ran), then the BatchNorm buffers' finiteness.
void update_step(AutoEncoder& model, Adam& opt, Update update, const std::string& where, InjectNan inject,
                 bool sharded) {
  if (update == Update::AfterBackward) {
    CompletedSlots completed(model, opt, where, inject, sharded);
    for (size_t slot = 0; slot < opt.slots().size(); ++slot) completed.add(slot);
    completed.flush();
  }
  StageTimer timer("optimiser");
  check_finite_buffers(model, where);
}

}  // namespace

LossValues checked_loss(const Tensor& Y, const LossTargets& t, const LossWeights& weights, Reduction reduction,
                        const std::string& where, std::optional<Reduction> l1_reduction) {
  LossValues v = combined_loss(Y, t, weights, reduction, l1_reduction);
  for (auto& [name, value] : v.terms)
    QLOSS_CHECK(std::isfinite(value), where, ": the ", name, " loss is ", value,
                " — training stopped; the last checkpoint is the last good state");
  return v;
}

LossValues train_step(AutoEncoder& model, Adam& opt, const LossTargets& t, Rng& uv, const LossWeights& weights,
                      Reduction reduction, const std::string& where, InjectNan inject,
                      std::optional<Reduction> l1_reduction, Update update, const BatchShard& shard) {
  const bool sharded = shard.global > 0 && batch_comm().size() > 1;
  Tensor Y = model.forward(t.points, &uv, shard);                                  // forward
  LossValues v = loss_step(Y, t, weights, reduction, where, l1_reduction, inject);  // loss
  if (sharded) {  // this shard's part of the whole batch's mean
    const float part = float(double(t.points.size(0)) / double(shard.global));
    v.total = mul_scalar(v.total, part);
    for (auto& term : v.terms) term.second *= part;
  }
  backward_step(model, opt, v.total, update, where, inject, sharded);  // backward
  update_step(model, opt, update, where, inject, sharded);             // update
  return v;
}

}  // namespace qloss
