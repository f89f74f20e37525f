// shard.cpp: the checks and the agreed stop of data-parallel training (shard.h).
#include "tools/train/shard.h"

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

bool any_rank_stops(bool stop) {
  double flag = stop ? 1.0 : 0.0;
  if (batch_comm().size() > 1) batch_comm().sum(&flag, 1);
  return flag > 0.0;
}

}  // namespace qloss
