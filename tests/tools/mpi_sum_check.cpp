// mpi_sum_check.cpp: tools/mpi/mpi_comm.h's sum() under mpirun (tests/tools/CMakeLists.txt runs it
// on 2, 3 and 4 ranks). Every rank must get, bit for bit, the tree sum of the R ranks' values —
// the ranks [0, R) split into the first ⌈R / 2⌉ and the rest, each half summed so, the halves added,
// in the values' own type: ((x_0 + x_1) + (x_2 + x_3)) for 4 ranks, (x_0 + x_1) + x_2 for 3 — for
// values whose sum depends on the order of the additions (magnitudes 2^-30 to 2^30 of both signs,
// and 1e16 + 1 − 1e16 + 1, which a rank-order sum gets wrong at 4 ranks), and for counts below, at
// and above R (some ranks own empty slices). Then the sums of a training step (core/batch_comm.h's
// ShardedSums): for batches of 1 to 16 shapes, each rank holds the tree sum of its shard of the
// shapes' values (core/batch_comm.h's tree_shards; a rank without shapes holds 1e30, to be left out)
// and every rank must get the tree sum over all the batch's shapes, by sum() and by start_sum().
// Exit 0, or 1 naming the first wrong value. Not a doctest suite: every rank is one process of the same program.
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/batch_comm.h"
#include "core/rng.h"
#include "core/tree_sum.h"
#include "tools/mpi/mpi_comm.h"

namespace {

// Rank q's i-th value.
double value(int q, int64_t i) {
  if (i % 5 == 0) return q % 2 ? 1.0 : (q % 4 ? -1e16 : 1e16);  // 1e16 + 1 − 1e16 + 1 ...: order matters
  qloss::Rng rng(uint64_t(q) * 1000003u + uint64_t(i), 5);
  const double mantissa = rng.uniform_double() * (rng.below(2) ? 1.0 : -1.0);
  return std::ldexp(mantissa, int(rng.below(61)) - 30);
}

// The tree sum of ranks [first, first + count)'s i-th values, written out here as the oracle.
template <class T>
T tree(int first, int count, int64_t i) {
  if (count == 1) return T(value(first, i));
  const int left = (count + 1) / 2;
  return tree<T>(first, left, i) + tree<T>(first + left, count - left, i);
}

// The values of [0, n) after a sum: those of `expected`, or a message naming the first that is not.
template <class T>
bool same(const qloss::BatchComm& comm, const std::vector<T>& v, const std::vector<T>& expected, const char* what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (std::memcmp(&v[i], &expected[i], sizeof(T)) != 0) {
      std::fprintf(stderr, "rank %d of %d: %s of %zu values: value %zu is %.17g, the tree sum is %.17g\n", comm.rank(),
                   comm.size(), what, v.size(), i, double(v[i]), double(expected[i]));
      return false;
    }
  return true;
}

// A batch of `shapes` sharded over the ranks: shape b's i-th value is value(b, i).
template <class T>
bool check_shards(qloss::BatchComm& comm, int64_t shapes, bool started) {
  const int64_t n = 1000;
  const std::vector<int64_t> bounds = qloss::tree_shards(shapes, comm.size());
  const int lo = int(bounds[size_t(comm.rank())]), hi = int(bounds[size_t(comm.rank()) + 1]);
  std::vector<T> v(static_cast<size_t>(n)), expected(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    v[size_t(i)] = lo < hi ? tree<T>(lo, hi - lo, i) : T(1e30);
    expected[size_t(i)] = tree<T>(0, int(shapes), i);
  }
  const qloss::ShardedSums order(shapes);
  if constexpr (std::is_same_v<T, float>) {
    if (started) {
      comm.start_sum(v.data(), n);
      comm.wait_sums();
    } else {
      comm.sum(v.data(), n);
    }
  } else {
    comm.sum(v.data(), n);
  }
  const std::string what = std::string(started ? "a started" : "a") + " sum over the shards of " +
                           std::to_string(shapes) + " shapes";
  return same(comm, v, expected, what.c_str());
}

template <class T>
bool check(qloss::BatchComm& comm, int64_t n, const char* type) {
  const int R = comm.size();
  std::vector<T> v(static_cast<size_t>(n)), expected(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    v[size_t(i)] = T(value(comm.rank(), i));
    expected[size_t(i)] = tree<T>(0, R, i);
  }
  comm.sum(v.data(), n);
  return same(comm, v, expected, (std::string(type) + " sum").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  bool ok = true;
  {
    qloss::MpiBatchComm comm(MPI_COMM_WORLD);
    qloss::set_batch_comm(&comm);  // batch_comm(), whose order ShardedSums sets
    for (int64_t n : {int64_t(0), int64_t(1), int64_t(comm.size() - 1), int64_t(comm.size()), int64_t(7),
                      int64_t(1000), int64_t(100003)}) {
      ok = check<double>(comm, n, "double") && ok;
      ok = check<float>(comm, n, "float") && ok;
    }
    for (int64_t shapes = 1; shapes <= 16; ++shapes) {
      ok = check_shards<double>(comm, shapes, false) && ok;
      ok = check_shards<float>(comm, shapes, false) && ok;
      ok = check_shards<float>(comm, shapes, true) && ok;
    }
    if (ok && comm.rank() == 0) std::printf("the tree sum on all %d ranks\n", comm.size());
    qloss::set_batch_comm(nullptr);
  }
  MPI_Finalize();
  return ok ? 0 : 1;
}
