// mpi_comm.h: the MPI communicator of qloss-mpi (core/batch_comm.h's BatchComm over an MPI_Comm).
//
// sum(values, n) is a deterministic allreduce: the buffer is cut into R slices, slice q =
// [q n / R, (q + 1) n / R); an MPI_Alltoallv hands rank q slice q of every rank's buffer; rank q adds
// those R partials in core/tree_sum.h's tree (in the values' own type: over the ranks, or over
// their shards of a global batch during a training step, BatchComm::sum_bounds); an
// MPI_Allgatherv gives every rank every summed slice. Each value is therefore added in one fixed
// order on one rank and copied to the others: the same bits on every rank and in every run, for any
// MPI library and network. It sends 2 (R − 1) / R of the buffer per rank, as a ring allreduce does
// (bandwidth-optimal), in two collectives rather than 2 (R − 1) ring steps.
//
// start_sum runs the same allreduce as MPI-3 nonblocking collectives on a duplicate of the
// communicator: its MPI_Ialltoallv is started at once; its slice is added and its
// MPI_Iallgatherv started when the next start_sum or wait_sums comes (so every rank starts the
// collectives of that communicator in one order); sums_done() tests the gatherings (MPI_Test, which
// also lets Open MPI progress them). Meanwhile sum() may run on the main communicator.
//
// Counts what it does (traffic(): calls, values, bytes this rank sent, seconds inside MPI) for
// `qloss-mpi bench`.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <deque>
#include <vector>

#include "core/batch_comm.h"

namespace qloss {

class MpiBatchComm final : public BatchComm {
 public:
  explicit MpiBatchComm(MPI_Comm comm);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* values, int64_t n) override;
  void sum(float* values, int64_t n) override;
  BatchTraffic traffic() const override { return traffic_; }
  void start_sum(float* values, int64_t n) override;
  int64_t sums_done() override;
  void wait_sums() override;

 private:
  template <class T>
  void reduce(T* values, int64_t n, MPI_Datatype type);
  void slices(int64_t n, std::vector<int>& counts, std::vector<int>& displs) const;

  // A started sum: the shards of its partials, its slices, the partials of this rank's slice, and
  // the request in flight.
  struct Started {
    float* values;
    int64_t n;
    std::vector<int64_t> bounds;
    std::vector<int> counts, displs, recv_counts, recv_displs;
    std::vector<float> partial;
    MPI_Request request = MPI_REQUEST_NULL;
    bool gathering = false;  // false: the MPI_Ialltoallv is in flight; true: the MPI_Iallgatherv
  };
  void gather(Started& s);  // the alltoallv done: add the slice, start the allgatherv

  MPI_Comm comm_, overlap_comm_;
  std::deque<Started> started_;  // not yet done, in starting order
  int64_t done_ = 0;
  int rank_ = 0, size_ = 1;
  std::vector<int> counts_, displs_, recv_counts_, recv_displs_;
  BatchTraffic traffic_;
};

}  // namespace qloss
