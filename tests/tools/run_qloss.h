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

#include "core/io/safetensors.h"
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

// A wrapper for a command line (before the program and its arguments; also mpirun's, before
// qloss-mpi): it runs the program in its own process (exec: the same pid) and, from the background,
// sends it `signal` (TERM, USR1, INT) once RUN/metrics.csv has `lines` lines (its header and
// lines - 1 epochs) — only on rank `rank` of an mpirun job unless `rank` is "all". The wait is for
// the file, not for a time, so it holds on a loaded machine; which step the signal lands in is not
// known.
inline std::string signal_wrapper(const std::string& signal, int lines, const std::string& run,
                                  const std::string& rank = "all") {
  const std::string script = temp_dir("signal_wrapper") + "/signal_when.sh";
  std::ofstream(script) << "sig=$1 lines=$2 file=$3 rank=$4; shift 4\n"
                           "if [ \"$rank\" = all ] || [ \"$rank\" = \"$OMPI_COMM_WORLD_RANK\" ]; then\n"
                           "  (while kill -0 $$ 2>/dev/null && [ \"$(cat \"$file\" 2>/dev/null | wc -l)\" -lt \"$lines\" ]; do\n"
                           "     sleep 0.02; done; kill -s \"$sig\" $$ 2>/dev/null) >/dev/null 2>&1 &\n"
                           "fi\n"
                           "exec \"$@\"\n";
  return "sh " + shell_quoted(script) + " " + signal + " " + std::to_string(lines) + " " +
         shell_quoted(run + "/metrics.csv") + " " + rank;
}

// The epoch a run folder's last.safetensors continues in (0-based), from its metadata.
inline int64_t checkpoint_epoch(const std::string& run) {
  return std::stoll(load_safetensors(run + "/last.safetensors").metadata.at("epoch"));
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
