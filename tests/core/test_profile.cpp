// test_profile.cpp: core/profile.h's stage table — nesting, and the serial and waiting seconds that
// parallel_for reports (what `qloss bench` prints beside each stage). Sleeps of tens of
// milliseconds with wide margins: the checks hold on a loaded machine too.
#include <doctest/doctest.h>

#include <chrono>
#include <string>
#include <thread>

#include "core/gemm.h"
#include "core/parallel.h"
#include "core/profile.h"

namespace qloss::test {

static void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

static StageTime stage(const std::string& name) {
  for (const StageTime& s : profile_read())
    if (s.name == name) return s;
  FAIL("no stage ", name);
  return {};
}

TEST_CASE("profile: stages nest flat, and parallel loops split serial from waiting time") {
  const int before = num_threads();
  set_num_threads(2);
  profile_enable(true);
  profile_reset();
  {
    StageTimer outer("outer");
    sleep_ms(30);  // serial: one thread working
    {
      StageTimer inner("inner");
      // Two chunks: one sleeps 60 ms, the other returns at once and waits for it.
      parallel_for(2, 1, [](int64_t c0, int64_t) {
        if (c0 == 0) sleep_ms(60);
      });
    }
  }
  profile_enable(false);
  const StageTime outer = stage("outer"), inner = stage("inner");
  // The inner stage's time is taken out of the outer one.
  CHECK(outer.seconds >= 0.025);
  CHECK(outer.seconds < inner.seconds);
  CHECK(inner.seconds >= 0.055);
  // outer's own time is all serial; inner's is all in the loop, where one thread waited ~60 ms.
  CHECK(outer.serial == doctest::Approx(outer.seconds).epsilon(1e-9));
  CHECK(outer.waiting == 0.0);
  CHECK(inner.serial < 0.5 * inner.seconds);
  CHECK(inner.waiting >= 0.04);
  CHECK(inner.waiting <= 2.0 * inner.seconds);  // at most both threads for the whole loop
  set_num_threads(before);
}

TEST_CASE("profile: at one thread, or with profiling off, a loop is not parallel time") {
  const int before = num_threads();
  set_num_threads(1);
  profile_enable(true);
  profile_reset();
  {
    StageTimer s("one thread");
    parallel_for(2, 1, [](int64_t, int64_t) { sleep_ms(20); });
  }
  profile_enable(false);
  const StageTime s = stage("one thread");
  CHECK(s.seconds >= 0.035);
  CHECK(s.serial == doctest::Approx(s.seconds).epsilon(1e-9));
  CHECK(s.waiting == 0.0);
  profile_reset();
  { StageTimer off("off"); }
  CHECK(profile_read().empty());
  set_num_threads(before);
}

TEST_CASE("profile: the thread-seconds in products are counted in the stage that runs them") {
  const int before = num_threads();
  set_num_threads(2);
  const int64_t n = 256;
  std::vector<float> a(size_t(n * n), 1.0f), c(size_t(n * n));
  profile_enable(true);
  profile_reset();
  {
    StageTimer s("products");
    for (int r = 0; r < 4; ++r) Gemm{.M = n, .N = n, .K = n, .accumulate = false}.run(a.data(), a.data(), c.data());
    { StageTimer t("none"); sleep_ms(10); }
  }
  profile_enable(false);
  const StageTime with = stage("products"), without = stage("none");
  CHECK(c[0] == float(n));
  CHECK(with.products > 0.0);
  CHECK(with.products <= 2.0 * with.seconds * 1.001);  // a product outside loops holds both threads
  CHECK(without.products == 0.0);
  set_num_threads(before);
}

}  // namespace qloss::test
