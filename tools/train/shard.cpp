// shard.cpp: the shards, their note and the agreed stop of data-parallel training (shard.h).
#include "tools/train/shard.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/batch_comm.h"
#include "core/tree_sum.h"

namespace qloss {

Shard shard_of(int64_t m, int rank, int ranks) {
  const std::vector<int64_t> bounds = tree_shards(m, ranks);
  const Shard s{bounds[size_t(rank)], bounds[size_t(rank) + 1]};
  return s.lo < s.hi ? s : Shard{m - 1, m};  // no shapes: the last one again (the sums leave it out)
}

// The fewest and the most shapes of the ranks' shards of a batch of m.
static std::pair<int64_t, int64_t> extremes(int64_t m, int ranks) {
  const std::vector<int64_t> bounds = tree_shards(m, ranks);
  std::pair<int64_t, int64_t> e{m, 0};
  for (size_t r = 0; r + 1 < bounds.size(); ++r) {
    e.first = std::min(e.first, bounds[r + 1] - bounds[r]);
    e.second = std::max(e.second, bounds[r + 1] - bounds[r]);
  }
  return e;
}

static std::string in_shards(const std::string& what, int64_t m, int ranks) {
  const auto [least, most] = extremes(m, ranks);
  return what + std::to_string(m) + " in shards of " + std::to_string(least) + " to " + std::to_string(most) + " shapes";
}

void note_shards(int64_t batch, int64_t shapes, int ranks) {
  if (ranks == 1 || batch_comm().rank() != 0) return;
  const int64_t full = std::min(batch, shapes);            // an epoch of fewer shapes is one batch
  const int64_t last = shapes > batch ? shapes % batch : 0;  // a last batch of one shape is dropped (trainer.cpp)
  std::string note;
  bool idle = false;  // a rank without shapes in some batch
  const auto [least, most] = extremes(full, ranks);
  if (least != most) {
    std::string even;
    for (int r = 2; r <= full; ++r)
      if (extremes(full, r).first == extremes(full, r).second) even += (even.empty() ? "" : ", ") + std::to_string(r);
    note = in_shards("each batch of ", full, ranks) + " (" + even + " ranks split it evenly)";
    idle = least == 0;
  }
  if (last > 1 && extremes(last, ranks).first == 0) {  // a short batch: noted when a rank has no shapes
    note += (note.empty() ? "" : "; ") + in_shards("the epoch's last batch of ", last, ranks);
    idle = true;
  }
  if (note.empty()) return;
  std::fprintf(stderr,
               "qloss-mpi: %d ranks, %s — every shard a node of the batch's sum tree, so that the run is "
               "byte-identical to one process%s\n",
               ranks, note.c_str(), idle ? "; a rank without shapes repeats the batch's last one, left out of the sums" : "");
}

int any_rank_stops(int signal) {
  const int order[3] = {SIGTERM, SIGUSR1, SIGINT};
  double asked[3];  // how many ranks were asked to stop by each
  for (int i = 0; i < 3; ++i) asked[i] = signal == order[i] ? 1.0 : 0.0;
  if (batch_comm().size() > 1) batch_comm().sum(asked, 3);
  for (int i = 0; i < 3; ++i)
    if (asked[i] > 0.0) return order[i];
  return 0;
}

}  // namespace qloss
