// mpi_comm.cpp: the deterministic allreduce (mpi_comm.h).
#include "tools/mpi/mpi_comm.h"

#include <algorithm>
#include <climits>

#include "core/batch_comm.h"
#include "core/error.h"
#include "core/tree_sum.h"

namespace qloss {

MpiBatchComm::MpiBatchComm(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  MPI_Comm_dup(comm_, &overlap_comm_);  // start_sum's channel (freed by MPI_Finalize)
  counts_.resize(size_t(size_));
  displs_.resize(size_t(size_));
  recv_counts_.resize(size_t(size_));
  recv_displs_.resize(size_t(size_));
}

// Slice q of n values: [q n / R, (q + 1) n / R).
void MpiBatchComm::slices(int64_t n, std::vector<int>& counts, std::vector<int>& displs) const {
  QLOSS_CHECK(n <= INT_MAX, "qloss-mpi: a sum of ", n, " values is more than MPI's int counts hold");
  counts.resize(size_t(size_));
  displs.resize(size_t(size_));
  for (int q = 0; q < size_; ++q) {
    displs[size_t(q)] = int(int64_t(q) * n / size_);
    counts[size_t(q)] = int(int64_t(q + 1) * n / size_) - displs[size_t(q)];
  }
}

// Rank q's part of this rank's slice is partial[q * mine, (q + 1) * mine), its sum over the shard
// [bounds[q], bounds[q + 1]) (BatchComm::sum_bounds): their sum, added in core/tree_sum.h's tree
// over the shards in T, into out[0, mine).
template <class T>
static void add_partials(std::vector<T>& partial, const std::vector<int64_t>& bounds, int mine, T* out) {
  tree_sum_shards(partial.data(), bounds, mine, mine);
  std::copy(partial.begin(), partial.begin() + mine, out);
}

void MpiBatchComm::sum(double* values, int64_t n) { reduce(values, n, MPI_DOUBLE); }
void MpiBatchComm::sum(float* values, int64_t n) { reduce(values, n, MPI_FLOAT); }

template <class T>
void MpiBatchComm::reduce(T* values, int64_t n, MPI_Datatype type) {
  if (size_ == 1 || n <= 0) return;
  const double start = MPI_Wtime();
  const int R = size_;
  slices(n, counts_, displs_);
  const int mine = counts_[size_t(rank_)], at = displs_[size_t(rank_)];
  // Rank q's part of slice `rank_` at partial[q * mine, (q + 1) * mine).
  std::vector<T> partial(size_t(mine) * size_t(R));
  for (int q = 0; q < R; ++q) recv_counts_[size_t(q)] = mine, recv_displs_[size_t(q)] = q * mine;
  MPI_Alltoallv(values, counts_.data(), displs_.data(), type, partial.data(), recv_counts_.data(),
                recv_displs_.data(), type, comm_);
  add_partials(partial, sum_bounds(), mine, values + at);
  MPI_Allgatherv(MPI_IN_PLACE, 0, type, values, counts_.data(), displs_.data(), type, comm_);
  traffic_.calls += 1;
  traffic_.values += n;
  traffic_.bytes_sent += int64_t(sizeof(T)) * ((n - mine) + int64_t(mine) * (R - 1));
  traffic_.seconds += MPI_Wtime() - start;
}

void MpiBatchComm::start_sum(float* values, int64_t n) {
  if (size_ == 1 || n <= 0) return void(++done_);
  const double start = MPI_Wtime();
  if (!started_.empty() && !started_.back().gathering) gather(started_.back());  // one order on every rank
  started_.push_back({values, n, sum_bounds(), {}, {}, {}, {}, {}, MPI_REQUEST_NULL, false});
  Started& s = started_.back();
  slices(n, s.counts, s.displs);
  const int mine = s.counts[size_t(rank_)];
  s.partial.resize(size_t(mine) * size_t(size_));
  s.recv_counts.assign(size_t(size_), mine);
  for (int q = 0; q < size_; ++q) s.recv_displs.push_back(q * mine);
  MPI_Ialltoallv(values, s.counts.data(), s.displs.data(), MPI_FLOAT, s.partial.data(), s.recv_counts.data(),
                 s.recv_displs.data(), MPI_FLOAT, overlap_comm_, &s.request);
  traffic_.calls += 1;
  traffic_.values += n;
  traffic_.bytes_sent += int64_t(sizeof(float)) * ((n - mine) + int64_t(mine) * (size_ - 1));
  traffic_.seconds += MPI_Wtime() - start;
}

void MpiBatchComm::gather(Started& s) {
  MPI_Wait(&s.request, MPI_STATUS_IGNORE);
  const int mine = s.counts[size_t(rank_)], at = s.displs[size_t(rank_)];
  add_partials(s.partial, s.bounds, mine, s.values + at);
  MPI_Iallgatherv(MPI_IN_PLACE, 0, MPI_FLOAT, s.values, s.counts.data(), s.displs.data(), MPI_FLOAT, overlap_comm_,
                  &s.request);
  s.gathering = true;
}

int64_t MpiBatchComm::sums_done() {
  const double start = MPI_Wtime();
  while (!started_.empty() && started_.front().gathering) {
    int finished = 0;
    MPI_Test(&started_.front().request, &finished, MPI_STATUS_IGNORE);
    if (!finished) break;
    started_.pop_front();
    ++done_;
  }
  if (!started_.empty() && !started_.front().gathering) {  // let the alltoallv progress (gather() waits for it)
    int finished = 0;
    MPI_Test(&started_.front().request, &finished, MPI_STATUS_IGNORE);
  }
  traffic_.seconds += MPI_Wtime() - start;
  return done_;
}

void MpiBatchComm::wait_sums() {
  const double start = MPI_Wtime();
  for (Started& s : started_) {
    if (!s.gathering) gather(s);
    MPI_Wait(&s.request, MPI_STATUS_IGNORE);
    ++done_;
  }
  started_.clear();
  traffic_.seconds += MPI_Wtime() - start;
}

}  // namespace qloss
