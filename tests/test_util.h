// test_util.h: paths to test data for every suite.
//
// shared_path("data/abc/x.obj") is the file in ../shared (or $QLOSS_SHARED) when that folder
// exists, and "" when it does not: tests on real data skip themselves then. fixture_path(name)
// is a committed file under tests/fixtures/.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <string>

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

// A fresh empty folder under the build tree's temp area for a test to write into.
inline std::string temp_dir(const std::string& name) {
  std::filesystem::path p = std::filesystem::temp_directory_path() / ("qloss_test_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace qloss::test
