// mpi_comm.h: the MPI communicator of qloss-mpi (nn/batch_comm.h's BatchComm over an MPI_Comm).
//
// sum(values, n) is a deterministic allreduce: the buffer is cut into R slices, slice q =
// [q n / R, (q + 1) n / R); an MPI_Alltoallv hands rank q slice q of every rank's buffer; rank q adds
// those R partials in rank order 0, 1, ..., R − 1 (floats in double, rounded once); an
// MPI_Allgatherv gives every rank every summed slice. Each value is therefore added in one fixed
// order on one rank and copied to the others: the same bits on every rank and in every run, for any
// MPI library and network. It sends 2 (R − 1) / R of the buffer per rank, as a ring allreduce does
// (bandwidth-optimal), in two collectives rather than 2 (R − 1) ring steps.
//
// Counts what it does (traffic(): calls, values, bytes this rank sent, seconds inside MPI) for
// `qloss-mpi bench`.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <vector>

#include "nn/batch_comm.h"

namespace qloss {

class MpiBatchComm final : public BatchComm {
 public:
  explicit MpiBatchComm(MPI_Comm comm);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* values, int64_t n) override;
  void sum(float* values, int64_t n) override;
  BatchTraffic traffic() const override { return traffic_; }

 private:
  template <class T>
  void reduce(T* values, int64_t n, MPI_Datatype type);

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::vector<int> counts_, displs_, recv_counts_, recv_displs_;
  BatchTraffic traffic_;
};

}  // namespace qloss
