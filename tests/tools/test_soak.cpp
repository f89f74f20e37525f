// test_soak.cpp: a long run of tiny steps must not leak (issue #18).
//
// 80 epochs of the tiny setup (tiny_dataset.h: 16 augmented shapes an epoch in batches of 3, so
// 5 steps; 400 steps in all, each epoch ending with a test evaluation, two CSV files and one or
// two checkpoints written atomically). After every epoch the test reads this process's resident
// memory (VmRSS) and its open file descriptors (/proc/self/fd): once the first epoch has warmed
// the allocator, memory may grow by at most kRssBound (measured: 68 KiB over 79 epochs, from
// 6172 KiB; the CSV texts alone grow by about 12 KiB) and the descriptors not at all. Under
// AddressSanitizer freed memory sits in its quarantine, so only the descriptors are checked there.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "tests/tools/tiny_dataset.h"
#include "tools/memory.h"
#include "tools/train/trainer.h"

namespace qloss::test {

namespace fs = std::filesystem;

constexpr int64_t kEpochs = 80;
constexpr int64_t kRssBound = 256 << 10;  // bytes of growth allowed after epoch 1

static int64_t open_descriptors() {
  int64_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
  return n;  // the iterator's own descriptor included, the same every time
}

TEST_CASE("soak: 400 training steps keep memory flat after the first epoch and leak no file descriptor") {
  const std::string data = tiny_dataset("soak");
  TrainConfig c = tiny_config(data, temp_dir("soak") + "/run", 1);
  c.epochs = kEpochs;
  fs::create_directories(c.out);
  std::vector<int64_t> rss, fds;
  c.on_epoch = [&](int64_t, double) {
    rss.push_back(resident_bytes());
    fds.push_back(open_descriptors());
  };
  REQUIRE(run_training(c, false) == 0);
  REQUIRE(rss.size() == size_t(kEpochs));
  const int64_t first = rss.front(), highest = *std::max_element(rss.begin() + 1, rss.end());
  MESSAGE("resident memory after epoch 1: ", first / 1024, " KiB; highest after: ", highest / 1024,
          " KiB; after epoch ", kEpochs, ": ", rss.back() / 1024, " KiB; open descriptors: ", fds.front());
#if !defined(__SANITIZE_ADDRESS__)
  CHECK(highest - first <= kRssBound);
#endif
  for (size_t e = 1; e < fds.size(); ++e) {
    CAPTURE(e + 1);
    CHECK(fds[e] == fds.front());
  }
}

}  // namespace qloss::test
