// run_qloss.h: the qloss binary (QLOSS_BINARY, set by tests/tools/CMakeLists.txt) run as a user
// runs it, for the tests of whole commands: the run, a file's bytes, a
// dataset folder's files, the tiny training flags.
#pragma once
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "tests/fault_env.h"
#include "tests/test_util.h"

namespace qloss::test {

// Runs `qloss ARGS` through the shell with the environment assignments `env` ("" for none), after
// prepare() ran in the child (tests/fault_env.h: limit_file_size, become_nobody); `binary` is the
// build's qloss unless a test runs a copy (binary_for_nobody).
inline Ran run_qloss(const std::string& args, const std::string& env = "", const std::function<void()>& prepare = {},
                     const std::string& binary = QLOSS_BINARY) {
  return run_shell(env + (env.empty() ? "" : " ") + "exec " + shell_quoted(binary) + " " + args, prepare);
}

// A copy of qloss that the user nobody can run, for the tests that drop to nobody as root: the
// build's own binary is where the checkout is, which nobody may not reach (a clone in /root, mode
// 700 on Debian). The copy goes into a fresh folder of the temp area, mode 755, and must answer
// --version as nobody; when it cannot (a temp area nobody cannot enter), `path` is empty and `why`
// says why, for the test to skip with.
struct NobodyBinary {
  std::string path, why;
};
inline NobodyBinary binary_for_nobody() {
  namespace fs = std::filesystem;
  const std::string dir = temp_dir("nobody_bin"), copy = dir + "/qloss";
  fs::copy_file(QLOSS_BINARY, copy);
  const fs::perms rx = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                       fs::perms::others_exec;
  fs::permissions(dir, rx);
  fs::permissions(copy, rx);
  const Ran r = run_qloss("--version", "", become_nobody, copy);
  if (r.code == 0) return {copy, ""};
  return {"", "the user nobody cannot run a copy of qloss in " + dir + " (exit " + std::to_string(r.code) + ": " +
                  r.output.substr(0, r.output.find('\n')) + ")"};
}

// The tiny training setup of tiny_dataset.h, through the command's flags (the lite preset cut down).
inline std::string train_flags(const std::string& data, const std::string& out, int epochs = 3) {
  return "train --data " + data + " --out " + out + " --epochs " + std::to_string(epochs) +
         " --preset lite --k 4 --latent 16 --patches 4 --points 24 --loss chamfer=1,quadric=1,l1=0.1"
         " --batch 3 --lr-step 2 --augment --seed 7 --threads 1";
}

// Every file of a dataset folder except manifest.tsv (it records timings), by name.
inline std::map<std::string, std::string> dataset_files(const std::string& dir) {
  std::map<std::string, std::string> files;
  namespace fs = std::filesystem;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "manifest.tsv")
      files[fs::relative(e.path(), dir).string()] = bytes_of(e.path().string());
  return files;
}

}  // namespace qloss::test
