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
// prepare() ran in the child (tests/fault_env.h: limit_file_size, become_nobody).
inline Ran run_qloss(const std::string& args, const std::string& env = "", const std::function<void()>& prepare = {}) {
  return run_shell(env + (env.empty() ? "" : " ") + "exec " + QLOSS_BINARY + " " + args, prepare);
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
