// profile.cpp: the stage table behind StageTimer.
#include "core/profile.h"

#include <chrono>
#include <cstring>

namespace qloss {

static bool g_enabled = false, g_ops = false;
static std::vector<std::pair<std::string, double>> g_stages;
static thread_local StageTimer* g_open = nullptr;

static double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void profile_enable(bool on) { g_enabled = on; }
bool profile_enabled() { return g_enabled; }
void profile_ops(bool on) { g_ops = on; }
bool profile_ops_enabled() { return g_enabled && g_ops; }
void profile_reset() { g_stages.clear(); }
std::vector<std::pair<std::string, double>> profile_read() { return g_stages; }

StageTimer::StageTimer(const char* name) {
  if (!g_enabled || !name) return;
  name_ = name;
  outer_ = g_open;
  g_open = this;
  start_ = now_seconds();
}

StageTimer::~StageTimer() {
  if (!name_) return;
  const double elapsed = now_seconds() - start_;
  g_open = outer_;
  if (outer_) outer_->nested_ += elapsed;
  const double own = elapsed - nested_;
  for (auto& [stage, seconds] : g_stages)
    if (stage == name_) {
      seconds += own;
      return;
    }
  g_stages.emplace_back(name_, own);
}

}  // namespace qloss
