// overlap.cpp: the fast tier's training step, overlapped_step (overlap.h) — forward, loss, then a
// backward sweep that hands each parameter to Adam as soon as its gradient is complete
// (core/fast/wave_sweep.h), with MPI ranks after the gradient's sum across the ranks, in buckets
// whose sums run while the sweep goes on. Its plain counterpart is textbook_step (train_step.cpp).
#include "tools/train/overlap.h"

#include <cmath>
#include <cstdlib>
#include <deque>
#include <vector>

#include "core/autograd.h"
#include "core/fast/wave_sweep.h"
#include "core/profile.h"
#include "nn/finite.h"

namespace qloss {
namespace {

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
  CompletedSlots(AutoEncoder& model, Adam& opt, const std::string& where, bool sharded)
      : model_(model), opt_(opt), where_(where), sharded_(sharded),
        done_before_(sharded ? batch_comm().sums_done() : 0) {}
  ~CompletedSlots() {  // a check threw mid-sweep: no sum may still write into a bucket
    if (!in_flight_.empty()) batch_comm().wait_sums();
  }

  void add(size_t slot) {
    if (!sharded_) return update_slot(model_, opt_, slot, where_);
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
      for (size_t slot : b.slots) update_slot(model_, opt_, slot, where_);
      in_flight_.pop_front();
    }
  }

  AutoEncoder& model_;
  Adam& opt_;
  const std::string& where_;
  bool sharded_;
  int64_t done_before_, updated_ = 0, values_ = 0;
  std::vector<size_t> bucket_;
  std::deque<Bucket> in_flight_;
};

}  // namespace

LossValues overlapped_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss) {
  const bool sharded = loss.shard.global > 0 && batch_comm().size() > 1;
  const ShardedSums order(sharded ? loss.shard.global : 0);  // the ranks' sums in the batch's tree
  const LossValues v = forward_loss(model, batch, uv, loss);  // the whole batch's, on every rank
  {
    StageTimer timer("backward");  // and Adam inside it
    opt.zero_grad();
    opt.begin_step();
    CompletedSlots completed(model, opt, loss.where, sharded);
    backward(v.total, [&](TensorImpl& leaf) {
      const int64_t slot = opt.slot_of(&leaf);
      if (slot >= 0) completed.add(size_t(slot));
    });
    completed.flush();
  }
  StageTimer timer("optimiser");
  check_finite_buffers(model, loss.where);
  return v;
}

}  // namespace qloss
