// parallel.h: the only way qloss runs loops in parallel.
//
// Determinism by construction: the iteration space is cut into chunks of a fixed size that does
// not depend on the thread count; each chunk is processed by exactly one thread and writes only
// its own outputs; nothing is reduced across chunks inside the loop. A reduction that needs
// chunk partials stores them per chunk and combines them afterwards in chunk order.
#pragma once
#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "core/profile.h"

namespace qloss {

inline int num_threads() { return omp_get_max_threads(); }
inline void set_num_threads(int n) { omp_set_num_threads(n < 1 ? 1 : n); }

// Calls body(begin, end) for the chunks [0, grain), [grain, 2 grain), ... of [0, n).
// body must not throw (exceptions cannot leave an OpenMP region): validate before the loop.
// Called inside another loop's chunk (the fast tier's parallel_jobs, core/fast/parallel_jobs.h),
// the loop runs on that chunk's thread alone.
template <class Body>
void parallel_for(int64_t n, int64_t grain, Body&& body) {
  if (n <= 0) return;
  if (grain < 1) grain = 1;
  const int64_t chunks = (n + grain - 1) / grain;
  ParallelTimer timer(chunks > 1 && omp_get_max_threads() > 1);  // bench's serial and waiting seconds
#pragma omp parallel if (chunks > 1 && !omp_in_parallel())
  {
    const double start = timer.on() ? ParallelTimer::now() : 0.0;
#pragma omp for schedule(static) nowait
    for (int64_t c = 0; c < chunks; ++c) body(c * grain, std::min(n, (c + 1) * grain));
    if (timer.on()) timer.busy(omp_get_thread_num(), ParallelTimer::now() - start);
  }
}

// Number of chunks parallel_for(n, grain, ...) uses: the size of a per-chunk partials array.
inline int64_t chunk_count(int64_t n, int64_t grain) { return n <= 0 ? 0 : (n + grain - 1) / grain; }

}  // namespace qloss
