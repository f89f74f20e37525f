// profile.h: named stage timers for `qloss bench` — off unless switched on, and then cheap.
//
//   { StageTimer t("knn"); ... }      // adds the scope's wall time to the stage "knn"
//
// Stages are flat: a timer opened inside another stage's scope is subtracted from the outer one,
// so the stage times add up to the timed total (each second is counted once, in the innermost
// stage). Timers run on the calling thread only; open them outside parallel loops. With
// profiling off (the default) a StageTimer is a single branch; a null name times nothing.
//
// Each stage also gets its serial seconds: the part of its time the calling thread spent outside
// parallel_for's multi-threaded regions (core/parallel.h reports them through ParallelTimer), i.e.
// while any other thread had nothing to do. Time inside a region counts as parallel even where the
// threads' chunks are unequal; those waits are the stage's waiting thread-seconds (each thread's
// share of a region's wall time it spent after its own chunks were done).
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace qloss {

void profile_enable(bool on);
bool profile_enabled();
// With ops on (and profiling on), the reverse sweep times each node's backward as its own stage,
// "backward: OP" (core/autograd.cpp), taken out of the enclosing "backward".
void profile_ops(bool on);
bool profile_ops_enabled();
void profile_reset();
struct StageTime {
  std::string name;
  double seconds = 0.0;  // wall time of the stage's own scopes (nested stages taken out)
  double serial = 0.0;   // the part of seconds outside multi-threaded parallel regions
  double waiting = 0.0;  // thread-seconds threads waited inside those regions for the others
  double products = 0.0; // thread-seconds inside core/gemm.h's products (ProductTimer below)
};
// The stages, in the order they were first seen.
std::vector<StageTime> profile_read();

// parallel_for's hook: times one multi-threaded region opened outside any other region, and each
// thread's busy time in it (its chunks). Free with profiling off (one branch); the region's seconds
// are taken out of the enclosing stages' serial time, and the threads' waits inside it are added
// to their waiting time.
class ParallelTimer {
 public:
  explicit ParallelTimer(bool multi_threaded);
  ~ParallelTimer();
  ParallelTimer(const ParallelTimer&) = delete;
  ParallelTimer& operator=(const ParallelTimer&) = delete;
  bool on() const { return start_ >= 0.0; }
  void busy(int thread, double seconds) { busy_[size_t(thread)] = seconds; }  // each thread its own slot
  static double now();

 private:
  double start_ = -1.0;  // negative when not timing
  std::vector<double> busy_;
};

// core/gemm.h's hook: the thread-seconds inside matrix products (Gemm::run), counted in the
// enclosing stages. A product called outside parallel loops holds all T threads for its wall time
// (its waits included), one called inside a loop's chunk holds its thread.
class ProductTimer {
 public:
  ProductTimer();
  ~ProductTimer();
  ProductTimer(const ProductTimer&) = delete;
  ProductTimer& operator=(const ProductTimer&) = delete;

 private:
  double start_ = -1.0;  // negative when not timing
  int threads_ = 1;
};

class StageTimer {
 public:
  explicit StageTimer(const char* name);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  const char* name_ = nullptr;  // null when profiling is off
  double start_ = 0.0, nested_ = 0.0;
  double parallel_start_ = 0.0, nested_parallel_ = 0.0;  // the same for time in parallel regions
  double waiting_start_ = 0.0, nested_waiting_ = 0.0;    // and for threads' waits inside them
  double products_start_ = 0.0, nested_products_ = 0.0;  // and for the thread-seconds in products
  StageTimer* outer_ = nullptr;
};

}  // namespace qloss
