// shard.cpp: the checks and the agreed stop of data-parallel training (shard.h).
#include "tools/train/shard.h"

#include <csignal>
#include <string>

#include "core/batch_comm.h"
#include "core/error.h"

namespace qloss {

void check_shards(int64_t batch, int64_t shapes, int ranks) {
  if (ranks == 1) return;
  if (batch % ranks)
    throw UsageError("--batch " + std::to_string(batch) + " is not a multiple of the " + std::to_string(ranks) +
                     " ranks: each rank trains on an equal shard of every batch");
  const int64_t last = shapes % batch;
  if (last > 1 && last < ranks)
    throw UsageError("the train split's last batch of an epoch has " + std::to_string(last) + " shapes, fewer than the " +
                     std::to_string(ranks) + " ranks; choose another --batch or fewer ranks");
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
