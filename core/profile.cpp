// profile.cpp: the stage table behind StageTimer.
#include "core/profile.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>

namespace qloss {

static bool g_enabled = false, g_ops = false;
static std::vector<StageTime> g_stages;
static thread_local StageTimer* g_open = nullptr;
// Seconds in multi-threaded regions so far. Only the thread outside every region adds to it.
static thread_local double g_parallel = 0.0, g_waiting = 0.0;
static std::atomic<double> g_products{0.0};  // thread-seconds in products, from any thread

static double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void profile_enable(bool on) { g_enabled = on; }
bool profile_enabled() { return g_enabled; }
void profile_ops(bool on) { g_ops = on; }
bool profile_ops_enabled() { return g_enabled && g_ops; }
void profile_reset() {
  g_stages.clear();
  g_products = 0.0;
}
std::vector<StageTime> profile_read() { return g_stages; }

double ParallelTimer::now() { return now_seconds(); }

ParallelTimer::ParallelTimer(bool multi_threaded) {
  if (!g_enabled || !multi_threaded || omp_in_parallel()) return;
  busy_.assign(size_t(omp_get_max_threads()), -1.0);
  start_ = now_seconds();
}

ParallelTimer::~ParallelTimer() {
  if (start_ < 0.0) return;
  const double wall = now_seconds() - start_;
  g_parallel += wall;
  for (double b : busy_)
    if (b >= 0.0) g_waiting += std::max(0.0, wall - b);  // a thread the region did not start has no slot
}

ProductTimer::ProductTimer() {
  if (!g_enabled) return;
  threads_ = omp_in_parallel() ? 1 : omp_get_max_threads();
  start_ = now_seconds();
}

ProductTimer::~ProductTimer() {
  if (start_ >= 0.0) g_products.fetch_add((now_seconds() - start_) * threads_);
}

StageTimer::StageTimer(const char* name) {
  if (!g_enabled || !name) return;
  name_ = name;
  outer_ = g_open;
  g_open = this;
  parallel_start_ = g_parallel;
  waiting_start_ = g_waiting;
  products_start_ = g_products.load();
  start_ = now_seconds();
}

StageTimer::~StageTimer() {
  if (!name_) return;
  const double elapsed = now_seconds() - start_, in_parallel = g_parallel - parallel_start_,
               waited = g_waiting - waiting_start_, in_products = g_products.load() - products_start_;
  g_open = outer_;
  if (outer_) {
    outer_->nested_ += elapsed;
    outer_->nested_parallel_ += in_parallel;
    outer_->nested_waiting_ += waited;
    outer_->nested_products_ += in_products;
  }
  const double own = elapsed - nested_, own_serial = own - (in_parallel - nested_parallel_),
               own_waiting = waited - nested_waiting_, own_products = in_products - nested_products_;
  for (StageTime& stage : g_stages)
    if (stage.name == name_) {
      stage.seconds += own;
      stage.serial += own_serial;
      stage.waiting += own_waiting;
      stage.products += own_products;
      return;
    }
  g_stages.push_back({name_, own, own_serial, own_waiting, own_products});
}

}  // namespace qloss
