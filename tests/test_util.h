// test_util.h: paths to test data, temporary folders and skipping, for every suite.
//
// shared_path("data/abc/x.obj") is the file in ../shared (or $QLOSS_SHARED) when that folder
// exists, and "" when it does not: tests on real data skip themselves then, with skip(why).
// fixture_path(name) is a committed file under tests/fixtures/. temp_dir(name) is a fresh folder
// that is removed when the test process exits. bytes_of(path) is a file's bytes.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <doctest/doctest.h>
#include <unistd.h>

namespace qloss::test {

inline std::string shared_path(const std::string& rel) {
  const char* env = std::getenv("QLOSS_SHARED");
  std::filesystem::path root = env && *env ? env : QLOSS_SHARED_DIR;
  std::filesystem::path p = root / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

inline std::string fixture_path(const std::string& name) {
  return (std::filesystem::path(QLOSS_SOURCE_DIR) / "tests" / "fixtures" / name).string();
}

// A fresh empty folder in the system's temp area, removed with everything in it when the object
// is destroyed (kept when QLOSS_KEEP_TEST_DIRS is set, to look at after a failure). The process id
// keeps concurrent test runs (ctest -j, two build trees) apart; a forked child that exits never
// removes its parent's folders.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_((std::filesystem::temp_directory_path() / ("qloss_test_" + std::to_string(getpid()) + "_" + name))
                  .string()),
        owner_(getpid()) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    const char* keep = std::getenv("QLOSS_KEEP_TEST_DIRS");
    if (getpid() != owner_ || (keep && *keep)) return;
    std::error_code ec;  // a folder a test made read-only, or a mount still on it, stays: never throw here
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  pid_t owner_;
};

// The path of a fresh TempDir that lives until the test process exits, so a test case can keep
// the plain string (`const std::string base = temp_dir("crash")`).
inline std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, path, " is missing");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string temp_dir(const std::string& name) {
  static std::vector<std::unique_ptr<TempDir>> dirs;  // destroyed at exit
  dirs.push_back(std::make_unique<TempDir>(name));
  return dirs.back()->path();
}

// Skipping: ctest runs one test case per process. A case that cannot run here (no ../shared data,
// no root for a mount) calls `return skip("../shared/data/abc not found");`, which prints
// "skipped: WHY"; when every case of the process skipped and none failed, test_main.cpp exits
// with kSkipExitCode, which tests/CMakeLists.txt declares as SKIP_RETURN_CODE: ctest reports the
// test as skipped, not passed.
constexpr int kSkipExitCode = 77;

struct SkipCounts {
  int cases = 0;    // test cases started
  int skipped = 0;  // of them, those that called skip()
  bool current = false;
};
inline SkipCounts& skip_counts() {
  static SkipCounts counts;
  return counts;
}

inline void skip(const std::string& why) {
  MESSAGE("skipped: ", why);
  skip_counts().current = true;
}

}  // namespace qloss::test
