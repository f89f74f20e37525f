// profile.h: named stage timers for `qloss bench` — off unless switched on, and then cheap.
//
//   { StageTimer t("knn"); ... }      // adds the scope's wall time to the stage "knn"
//
// Stages are flat: a timer opened inside another stage's scope is subtracted from the outer one,
// so the stage times add up to the timed total (each second is counted once, in the innermost
// stage). Timers run on the calling thread only; open them outside parallel loops. With
// profiling off (the default) a StageTimer is a single branch; a null name times nothing.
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
// Stage names and accumulated seconds, in the order the stages were first seen.
std::vector<std::pair<std::string, double>> profile_read();

class StageTimer {
 public:
  explicit StageTimer(const char* name);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  const char* name_ = nullptr;  // null when profiling is off
  double start_ = 0.0, nested_ = 0.0;
  StageTimer* outer_ = nullptr;
};

}  // namespace qloss
