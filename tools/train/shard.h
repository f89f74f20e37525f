// shard.h: data-parallel training (core/batch_comm.h, R ranks) — which shapes of each batch a rank
// trains on, and a stop every rank agrees on. With one process the shard is the whole batch.
//
// Rank r trains on shapes [lo, hi) of each global batch of m shapes: node r of the batch's sum tree
// (core/batch_comm.h's tree_shards(m, R)), so that the ranks' partial sums, added in that tree's
// order, have the single process's bits at any R and any m. The shards are as even as nodes of the
// tree can be: equal when R is a power of two dividing m, else the largest under twice m / R (16
// shapes over 3 ranks: 4, 4 and 8). A rank left without shapes (m < R, e.g. an epoch's short
// last batch) trains on the batch's last shape, and the sums leave its partials out.
#pragma once
#include <cstdint>

namespace qloss {

struct Shard {
  int64_t lo, hi;
};

Shard shard_of(int64_t m, int rank, int ranks);

// Rank 0 says on stderr, in one line, when the ranks' shards of a full batch of `batch` shapes are
// unequal (their sizes, and the rank counts that split it evenly), or when a rank is left without
// shapes in an epoch's last batch (of `shapes` % `batch`). Nothing with one rank.
void note_shards(int64_t batch, int64_t shapes, int ranks);

// The signal some rank was asked to stop by (SIGINT: Ctrl-C or --stop-after-steps; SIGTERM;
// SIGUSR1), 0 when none was — `signal` is this rank's: all stop at the same step, with the same exit
// code (SIGTERM before SIGUSR1 before SIGINT when ranks got different ones). (The loss values need
// no sum: every rank's are the whole batch's, core's batch_mean.)
int any_rank_stops(int signal);

}  // namespace qloss
