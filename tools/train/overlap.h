// overlap.h: the fast tier's training step. The same arithmetic as textbook_step
// (tools/train/train_step.h) in another order, for memory and for MPI:
//   * Adam inside the backward: each parameter is updated, and its gradient freed, as soon as the
//     reverse sweep has completed it (core/fast/wave_sweep.h, backward(root, hook)), so the
//     gradients of the whole model never exist together;
//   * data-parallel (loss.shard.global > 0, batch_comm() of R > 1 ranks: tools/mpi/): `batch` is
//     this rank's shard of a global batch. Every reduction of the losses is core's batch_mean over
//     the whole batch, so the loss values are the whole batch's on every rank and each rank's
//     gradients its shard's part. Every sum across the ranks adds their shards' partials in the
//     batch's own tree (core/batch_comm.h's ShardedSums, held for the step), so it has the single
//     process's bits. The parameters' gradients, once complete, are so summed before Adam uses them, so every rank makes the same update: in buckets
//     of about 4 MB in the order the sweep completes them, each sum started
//     (batch_comm().start_sum) as soon as its bucket is full and running while the sweep goes on.
#pragma once
#include "tools/train/train_step.h"

namespace qloss {

LossValues overlapped_step(AutoEncoder& model, Adam& opt, const LossTargets& batch, Rng& uv, const StepLoss& loss);

}  // namespace qloss
