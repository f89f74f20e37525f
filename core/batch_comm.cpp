// batch_comm.cpp: the single-process communicator and the process-wide pointer.
#include "core/batch_comm.h"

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

LocalPass::LocalPass() : saved_(g_comm) { g_comm = &g_single; }

LocalPass::~LocalPass() { g_comm = saved_; }

}  // namespace qloss
