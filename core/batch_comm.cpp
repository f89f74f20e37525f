// batch_comm.cpp: the single-process communicator, the process-wide pointer and the order of the sums.
#include "core/batch_comm.h"

#include "core/tree_sum.h"

namespace qloss {
namespace {

class SingleProcess final : public BatchComm {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(double*, int64_t) override {}
  void sum(float*, int64_t) override {}
};

SingleProcess g_single;
BatchComm* g_comm = &g_single;

}  // namespace

BatchComm& batch_comm() { return *g_comm; }

void set_batch_comm(BatchComm* comm) { g_comm = comm ? comm : &g_single; }

void BatchComm::set_batch_shapes(int64_t shapes) {
  batch_shapes_ = shapes;
  bounds_.clear();
}

const std::vector<int64_t>& BatchComm::sum_bounds() {
  if (!bounds_.empty()) return bounds_;
  if (batch_shapes_ > 0) return bounds_ = tree_shards(batch_shapes_, size());
  bounds_.resize(size_t(size()) + 1);
  for (size_t r = 0; r < bounds_.size(); ++r) bounds_[r] = int64_t(r);
  return bounds_;
}

ShardedSums::ShardedSums(int64_t shapes) : saved_(batch_comm().batch_shapes()) { batch_comm().set_batch_shapes(shapes); }

ShardedSums::~ShardedSums() { batch_comm().set_batch_shapes(saved_); }

LocalPass::LocalPass() : saved_(g_comm) { g_comm = &g_single; }

LocalPass::~LocalPass() { g_comm = saved_; }

}  // namespace qloss
