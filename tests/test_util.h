// test_util.h: paths to test data for every suite.
//
// shared_path("data/abc/x.obj") is the file in ../shared (or $QLOSS_SHARED) when that folder
// exists, and "" when it does not: tests on real data skip themselves then. fixture_path(name)
// is a committed file under tests/fixtures/.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <string>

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

// A fresh empty folder in the system's temp area for a test to write into; the process id keeps
// concurrent test runs (ctest -j, two build trees) apart.
inline std::string temp_dir(const std::string& name) {
  std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("qloss_test_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace qloss::test
