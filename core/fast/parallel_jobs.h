// fast/parallel_jobs.h: the fast tier's coarse parallelism — whole ops one per thread (the
// decoder's patches, nn/fast/patch_fused.cpp; groups of the reverse sweep, wave_sweep.cpp). Built
// on parallel_for (core/parallel.h), so its determinism holds: each job runs on one thread, and the
// loops inside a job run on that thread alone.
#pragma once
#include <exception>
#include <vector>

#include "core/parallel.h"

namespace qloss {

// The threads a parallel_for called here would use: 1 inside another loop's chunk.
inline int threads_here() { return omp_in_parallel() ? 1 : num_threads(); }

// Calls job(i) for i in [0, n), one job per chunk, for work bigger than a loop (a decoder patch,
// a group of the reverse sweep) whose own loops then run on its thread alone. A job may throw:
// the loop finishes, and the exception of the lowest job that threw is rethrown after it.
template <class Job>
void parallel_jobs(int64_t n, Job&& job) {
  std::vector<std::exception_ptr> failed(size_t(std::max<int64_t>(n, 0)));
  parallel_for(n, 1, [&](int64_t i0, int64_t i1) {
    for (int64_t i = i0; i < i1; ++i) try {
        job(i);
      } catch (...) {
        failed[size_t(i)] = std::current_exception();
      }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace qloss
