// shard.h: data-parallel training (core/batch_comm.h, R ranks) — which shapes of each batch a rank
// trains on, and a stop every rank agrees on. With one process the shard is the whole batch.
//
// Rank r trains on shapes [lo, hi) of each global batch of m shapes, lo = r m / R, hi = (r + 1) m / R:
// equal shards of B / R (B % R == 0), and of a shorter last batch as even as they can be. Every
// rank needs at least one shape.
#pragma once
#include <cstdint>

namespace qloss {

struct Shard {
  int64_t lo, hi;
};

inline Shard shard_of(int64_t m, int rank, int ranks) { return {rank * m / ranks, (rank + 1) * m / ranks}; }

// UsageError when `batch` cannot be split over `ranks` for an epoch of `shapes` shapes.
void check_shards(int64_t batch, int64_t shapes, int ranks);

// The signal some rank was asked to stop by (SIGINT: Ctrl-C or --stop-after-steps; SIGTERM;
// SIGUSR1), 0 when none was — `signal` is this rank's: all stop at the same step, with the same exit
// code (SIGTERM before SIGUSR1 before SIGINT when ranks got different ones). (The loss values need
// no sum: every rank's are the whole batch's, core's batch_mean.)
int any_rank_stops(int signal);

}  // namespace qloss
