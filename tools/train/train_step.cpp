// train_step.cpp: the training step — forward, loss, backward, update — and its two update forms.
#include "tools/train/train_step.h"

#include <cmath>
#include <cstdlib>
#include <deque>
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
// a bucket of up to bucket_values() gradient values, whose sum across the ranks is started
// (batch_comm().start_sum, the gradients packed in slot order) when the bucket is full and runs
// while the sweep goes on; each later slot checks which sums are done and updates their slots, in
// order; flush() at the end of the sweep waits for the rest. A sum's values do not depend on how the
// buckets cut the model (each value is added in one fixed order), so the bucket size changes only how
// many sums a step makes (one per parameter would cost a latency each), how much of them overlaps
// the sweep and how many gradients wait at once (up to a few buckets of 4 MB).
class CompletedSlots {
 public:
  CompletedSlots(AutoEncoder& model, Adam& opt, const std::string& where, InjectNan inject, bool sharded)
      : model_(model), opt_(opt), where_(where), inject_(inject), sharded_(sharded),
        done_before_(sharded ? batch_comm().sums_done() : 0) {}
  ~CompletedSlots() {  // a check threw mid-sweep: no sum may still write into a bucket
    if (!in_flight_.empty()) batch_comm().wait_sums();
  }

  void add(size_t slot) {
    if (!sharded_) return update_slot(model_, opt_, slot, where_, inject_);
    update_done();
    const int64_t n = opt_.slots()[slot].param.numel();
    if (values_ > 0 && values_ + n > bucket_values()) start_bucket();
    bucket_.push_back(slot);
    values_ += n;
  }

  void flush() {
    if (!sharded_) return;
    start_bucket();
    {
      StageTimer communication("communication");
      batch_comm().wait_sums();
    }
    update_done();
  }

 private:
  struct Bucket {
    std::vector<size_t> slots;
    std::vector<float> packed;  // their gradients, in slot order, while the sum runs
  };

  // 1 Mi values (4 MB); QLOSS_TEST_BUCKET_VALUES=N (testing, tests/tools/test_mpi.cpp) makes them
  // smaller, so that a tiny model has many sums in flight.
  static int64_t bucket_values() {
    static const int64_t values = [] {
      const char* v = std::getenv("QLOSS_TEST_BUCKET_VALUES");
      return v && std::atoll(v) > 0 ? int64_t(std::atoll(v)) : int64_t(1) << 20;
    }();
    return values;
  }

  void start_bucket() {
    if (bucket_.empty()) return;
    StageTimer communication("communication");
    Bucket b{std::move(bucket_), std::vector<float>(size_t(values_))};
    int64_t at = 0;
    for (size_t slot : b.slots) {
      Tensor& p = opt_.slots()[slot].param;
      const float* g = p.grad_data();
      std::copy(g, g + p.numel(), b.packed.begin() + at);
      at += p.numel();
    }
    in_flight_.push_back(std::move(b));
    batch_comm().start_sum(in_flight_.back().packed.data(), values_);
    bucket_.clear();
    values_ = 0;
  }

  // Every bucket whose sum is done: its gradients back, then Adam on its slots.
  void update_done() {
    int64_t done;
    {
      StageTimer communication("communication");
      done = batch_comm().sums_done() - done_before_;
    }
    for (; updated_ < done; ++updated_) {
      Bucket& b = in_flight_.front();
      int64_t at = 0;
      for (size_t slot : b.slots) {
        Tensor& p = opt_.slots()[slot].param;
        std::copy(b.packed.begin() + at, b.packed.begin() + at + p.numel(), p.grad_data());
        at += p.numel();
      }
      for (size_t slot : b.slots) update_slot(model_, opt_, slot, where_, inject_);
      in_flight_.pop_front();
    }
  }

  AutoEncoder& model_;
  Adam& opt_;
  const std::string& where_;
  InjectNan inject_;
  bool sharded_;
  int64_t done_before_, updated_ = 0, values_ = 0;
  std::vector<size_t> bucket_;
  std::deque<Bucket> in_flight_;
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
  LossValues v = loss_step(Y, t, weights, reduction, where, l1_reduction, inject);  // loss: the whole batch's
  backward_step(model, opt, v.total, update, where, inject, sharded);  // backward
  update_step(model, opt, update, where, inject, sharded);             // update
  return v;
}

}  // namespace qloss
