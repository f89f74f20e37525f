// mpi_comm.cpp: the deterministic allreduce (mpi_comm.h).
#include "tools/mpi/mpi_comm.h"

#include <climits>

#include "core/error.h"

namespace qloss {

MpiBatchComm::MpiBatchComm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  counts_.resize(size_t(size_));
  displs_.resize(size_t(size_));
  recv_counts_.resize(size_t(size_));
  recv_displs_.resize(size_t(size_));
}

void MpiBatchComm::sum(double* values, int64_t n) { reduce(values, n, MPI_DOUBLE); }
void MpiBatchComm::sum(float* values, int64_t n) { reduce(values, n, MPI_FLOAT); }

template <class T>
void MpiBatchComm::reduce(T* values, int64_t n, MPI_Datatype type) {
  if (size_ == 1 || n <= 0) return;
  QLOSS_CHECK(n <= INT_MAX, "qloss-mpi: a sum of ", n, " values is more than MPI's int counts hold");
  const double start = MPI_Wtime();
  const int R = size_;
  for (int q = 0; q < R; ++q) {
    displs_[size_t(q)] = int(int64_t(q) * n / R);
    counts_[size_t(q)] = int(int64_t(q + 1) * n / R) - displs_[size_t(q)];
  }
  const int mine = counts_[size_t(rank_)], at = displs_[size_t(rank_)];
  // Rank q's part of slice `rank_` at partial[q * mine, (q + 1) * mine).
  std::vector<T> partial(size_t(mine) * size_t(R));
  for (int q = 0; q < R; ++q) recv_counts_[size_t(q)] = mine, recv_displs_[size_t(q)] = q * mine;
  MPI_Alltoallv(values, counts_.data(), displs_.data(), type, partial.data(), recv_counts_.data(),
                recv_displs_.data(), type, comm_);
  for (int i = 0; i < mine; ++i) {
    double acc = double(partial[size_t(i)]);
    for (int q = 1; q < R; ++q) acc += double(partial[size_t(q) * size_t(mine) + size_t(i)]);
    values[at + i] = T(acc);
  }
  MPI_Allgatherv(MPI_IN_PLACE, 0, type, values, counts_.data(), displs_.data(), type, comm_);
  traffic_.calls += 1;
  traffic_.values += n;
  traffic_.bytes_sent += int64_t(sizeof(T)) * ((n - mine) + int64_t(mine) * (R - 1));
  traffic_.seconds += MPI_Wtime() - start;
}

}  // namespace qloss
