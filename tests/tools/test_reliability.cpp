// test_reliability.cpp: qloss where the machine fails it (issue #18) — a disk that is full or
// over the file-size limit, two processes on one folder, names in split lists that are paths,
// folders that cannot be written or read.
//
// The `qloss` binary (QLOSS_BINARY) runs in forked children (tests/fault_env.h): under
// RLIMIT_FSIZE with SIGXFSZ ignored (every write past the limit fails with EFBIG), on a small
// tmpfs (ENOSPC; root only, else skipped), as the user nobody (permission bits count; root only).
// A failed write must exit 1 naming the file and the reason and leave the previous file whole, and
// the run must continue to the bytes of one never interrupted once the space is back.
#include <doctest/doctest.h>

#include <sys/file.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.h"
#include "core/io/folder_lock.h"
#include "core/io/safetensors.h"
#include "geometry/write_obj.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/train/sample.h"

namespace qloss::test {

namespace fs = std::filesystem;

static bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The message of a command that failed: exit code 1 and exactly one line, holding `part`.
static void check_one_line_failure(const Ran& r, const std::string& part) {
  CHECK_MESSAGE(r.code == 1, r.output);
  CHECK_MESSAGE(std::count(r.output.begin(), r.output.end(), '\n') == 1, r.output);
  CHECK_MESSAGE(contains(r.output, part), "expected: ", part, "\ngot: ", r.output);
}

// A run stopped (as by Ctrl-C) in epoch 2 of 2, with a run of the same flags never interrupted.
struct StoppedRun {
  std::string data, whole, cut;
};
static StoppedRun stopped_run(const std::string& tag) {
  StoppedRun s{tiny_dataset(tag), temp_dir(tag), ""};
  s.cut = s.whole + "/cut";
  s.whole += "/whole";
  REQUIRE(run_qloss(train_flags(s.data, s.whole, 2)).code == 0);
  const Ran stop = run_qloss(train_flags(s.data, s.cut, 2) + " --stop-after-steps 7");  // epoch 2, batch 2
  REQUIRE_MESSAGE(stop.code == 130, stop.output);
  return s;
}

// After a failed write: the checkpoint is the one from before, and a resume ends where the run
// never interrupted did.
static void check_resumes_to_whole(const StoppedRun& s, const std::string& last_before) {
  CHECK(bytes_of(s.cut + "/last.safetensors") == last_before);
  CHECK_NOTHROW(load_safetensors(s.cut + "/last.safetensors"));
  const Ran again = run_qloss("train --threads 1 --resume " + s.cut);
  REQUIRE_MESSAGE(again.code == 0, again.output);
  for (const char* file : {"metrics.csv", "last.safetensors"}) {
    CAPTURE(file);
    CHECK(bytes_of(s.cut + "/" + file) == bytes_of(s.whole + "/" + file));
  }
}

TEST_CASE("disk full: a checkpoint over the file-size limit (EFBIG) fails naming it, and the run resumes") {
  const StoppedRun s = stopped_run("efbig_train");
  const std::string last = bytes_of(s.cut + "/last.safetensors");
  REQUIRE(last.size() > 65536);  // the limit stops checkpoints, not the CSV files
  const Ran full = run_qloss("train --threads 1 --resume " + s.cut, "", [] { limit_file_size(65536); });
  CHECK_MESSAGE(full.code == 1, full.output);
  CHECK_MESSAGE(contains(full.output, "qloss train: cannot write '" + s.cut + "/"), full.output);
  CHECK_MESSAGE(contains(full.output, ".safetensors': " + std::string(std::strerror(EFBIG))), full.output);
  check_resumes_to_whole(s, last);
}

TEST_CASE("disk full: a full file system (ENOSPC, a small tmpfs) stops training naming the file, and with space again it resumes") {
  const StoppedRun s = stopped_run("enospc_train");
  const std::string disk = temp_dir("enospc_disk");
  int64_t used = 0;
  for (const auto& e : fs::directory_iterator(s.cut)) used += (int64_t(fs::file_size(e.path())) + 4095) / 4096 * 4096;
  const int64_t checkpoint = int64_t(fs::file_size(s.cut + "/last.safetensors"));
  // Room for the run and half a checkpoint: the first checkpoint of the resumed epoch cannot fit.
  Tmpfs tmpfs(disk, used + 16 * 4096 + checkpoint / 2);
  if (!tmpfs.ok()) return skip(tmpfs.why());
  StoppedRun on_disk = s;
  on_disk.cut = disk + "/cut";
  fs::copy(s.cut, on_disk.cut);
  const std::string last = bytes_of(on_disk.cut + "/last.safetensors");
  const Ran full = run_qloss("train --threads 1 --resume " + on_disk.cut);
  CHECK_MESSAGE(full.code == 1, full.output);
  CHECK_MESSAGE(contains(full.output, "qloss train: cannot write '" + on_disk.cut + "/"), full.output);
  CHECK_MESSAGE(contains(full.output, ".safetensors': " + std::string(std::strerror(ENOSPC))), full.output);
  for (const auto& e : fs::directory_iterator(on_disk.cut)) CHECK_MESSAGE(e.path().extension() != ".tmp", e.path());
  REQUIRE(tmpfs.resize(64 << 20));  // space again
  check_resumes_to_whole(on_disk, last);
}

// Four stretched spheres as OBJ files in base/meshes, and the prep flags that make 200-vertex samples
// of them (about 12 KB each) into `out`.
static std::string sphere_meshes(const std::string& base) {
  fs::create_directories(base + "/meshes");
  for (int i = 0; i < 4; ++i) {
    MatrixX3d V;
    MatrixX3i F;
    small_sphere(V, F);
    V.col(0) *= 1.0 + 0.2 * i;
    write_obj(base + "/meshes/part" + std::to_string(i) + ".obj", V, F);
  }
  return " " + base + "/meshes --vertices 200 --min-vertices 0 --metro-samples 100 --threads 1";
}

TEST_CASE("disk full: a sample over the file-size limit stops qloss prep naming it, and a rerun completes the dataset") {
  const std::string base = temp_dir("efbig_prep"), flags = sphere_meshes(base);
  REQUIRE(run_qloss("prep --out " + base + "/whole" + flags).code == 0);
  const Ran full = run_qloss("prep --out " + base + "/cut" + flags, "", [] { limit_file_size(4096); });
  CHECK_MESSAGE(full.code == 1, full.output);
  CHECK_MESSAGE(contains(full.output, "qloss prep: cannot write '" + base + "/cut/samples/part"), full.output);
  CHECK_MESSAGE(contains(full.output, std::strerror(EFBIG)), full.output);
  CHECK_FALSE(fs::exists(base + "/cut/train.txt"));  // no split lists naming samples that are not there
  const Ran again = run_qloss("prep --out " + base + "/cut" + flags);
  REQUIRE_MESSAGE(again.code == 0, again.output);
  CHECK(dataset_files(base + "/cut") == dataset_files(base + "/whole"));
}

TEST_CASE("disk full: a PNG or eval.csv over the file-size limit fails naming it, and the old file stays") {
  const std::string data = tiny_dataset("efbig_outputs"), base = temp_dir("efbig_outputs");
  REQUIRE(run_qloss(train_flags(data, base + "/run", 1)).code == 0);
  const std::string png = base + "/curves.png", render = "render --curves " + base + "/run/metrics.csv --out " + png;
  REQUIRE(run_qloss(render).code == 0);
  const std::string old_png = bytes_of(png);
  REQUIRE(old_png.size() > 2048);
  check_one_line_failure(run_qloss(render, "", [] { limit_file_size(2048); }),
                         "qloss render: cannot write '" + png + "': " + std::strerror(EFBIG));
  CHECK(bytes_of(png) == old_png);
  const std::string eval = "eval --threads 1 " + base + "/run --out " + base + "/eval";
  const Ran limited = run_qloss(eval, "", [] { limit_file_size(64); });
  CHECK_MESSAGE(limited.code == 1, limited.output);
  CHECK_MESSAGE(contains(limited.output, "qloss eval: cannot write '" + base + "/eval/eval.csv': " + std::strerror(EFBIG)),
                limited.output);
  CHECK_FALSE(fs::exists(base + "/eval/eval.csv"));
  CHECK_MESSAGE(run_qloss(eval).code == 0, "eval once the limit is gone");
}

TEST_CASE("two writers: train, resume and prep refuse a folder another process holds") {
  const std::string data = tiny_dataset("two_writers"), base = temp_dir("two_writers");
  REQUIRE(run_qloss(train_flags(data, base + "/run", 1)).code == 0);
  const std::string last = bytes_of(base + "/run/last.safetensors");
  const std::pair<std::string, std::string> cases[] = {
      {base + "/run", "train --threads 1 --resume " + base + "/run --epochs 2"},
      {base + "/fresh", train_flags(data, base + "/fresh", 1)},
      {base + "/dataset", "prep --synthetic 2 --out " + base + "/dataset --threads 1"},
  };
  for (const auto& [dir, args] : cases) {
    CAPTURE(args);
    const FolderLock held(dir, true);  // as another qloss process would hold it
    check_one_line_failure(run_qloss(args), dir + ": in use by another qloss process (it holds '" + dir + "/.lock')");
  }
  CHECK(bytes_of(base + "/run/last.safetensors") == last);
  CHECK_FALSE(fs::exists(base + "/fresh/config.json"));
  CHECK_FALSE(fs::exists(base + "/dataset/samples"));
}

TEST_CASE("two writers: a second --resume of a running train is refused, and SIGKILL of the first leaves no stale lock") {
  const std::string data = tiny_dataset("two_trains"), run = temp_dir("two_trains") + "/run";
  std::fflush(nullptr);
  const pid_t first = ::fork();
  REQUIRE(first >= 0);
  if (first == 0) {  // the first writer: a run far longer than the test
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    const std::string command = "exec " + shell_quoted(QLOSS_BINARY) + " " + train_flags(data, run, 1000000);
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first checkpoint is written after the lock is taken, before the first step.
  for (int i = 0; i < 600 && !fs::exists(run + "/last.safetensors"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  REQUIRE(fs::exists(run + "/last.safetensors"));
  check_one_line_failure(run_qloss("train --threads 1 --resume " + run), run + ": in use by another qloss process");
  check_one_line_failure(run_qloss(train_flags(data, run, 1)), run + ": in use by another qloss process");
  ::kill(first, SIGKILL);
  int status = 0;
  ::waitpid(first, &status, 0);
  CHECK(WIFSIGNALED(status));
  const Ran after = run_qloss("train --threads 1 --resume " + run + " --stop-after-steps 1");
  CHECK_MESSAGE(after.code == 130, after.output);  // it ran: the killed writer's lock went with it
}

// A dataset whose train.txt has `line` as its second line.
static std::string dataset_listing(const std::string& tag, const std::string& line) {
  const std::string dir = tiny_dataset(tag);
  std::ofstream(dir + "/train.txt", std::ios::binary | std::ios::trunc) << "shape0\n" << line << "\nshape1\n";
  return dir;
}

TEST_CASE("names: split lines that are paths, hold '..', NUL or control characters are refused with file and line") {
  const std::pair<std::string, std::string> bad[] = {
      {"../../../etc/passwd", "holds '..' (a name is not a path)"},
      {"..", "holds '..'"},
      {".", "is '.' (a name is not a path)"},
      {"/etc/passwd", "holds '/' (a name is not a path)"},
      {"sub/shape2", "holds '/'"},
      {std::string("shape\0" "2", 7), "holds the control character 0x00"},
      {"shape\t2", "holds the control character 0x09"},
      {"shape2\r", "holds the control character 0x0d"},
      {"shape\x1b[2J", "holds the control character 0x1b"},
  };
  int n = 0;
  for (const auto& [line, message] : bad) {
    CAPTURE(line);
    const std::string dir = dataset_listing("bad_name" + std::to_string(n++), line);
    CHECK_THROWS_WITH_AS(load_split(dir, "train", 0),
                         doctest::Contains((dir + "/train.txt:2: the sample name " + message).c_str()), Error);
  }
  CHECK(sample_name_problem("shape2_c0").empty());
  CHECK(sample_name_problem("a.b-c_d").empty());
  // Through the command: refused before any sample is opened, and before training.
  const std::string dir = dataset_listing("bad_name_cli", "../../../etc/passwd"), out = temp_dir("bad_name_cli") + "/run";
  const Ran r = run_qloss(train_flags(dir, out, 1));
  check_one_line_failure(r, "qloss train: " + dir + "/train.txt:2: the sample name holds '..'");
  CHECK_FALSE(contains(r.output, "passwd.safetensors"));
  CHECK_FALSE(fs::exists(out + "/config.json"));
}

TEST_CASE("names: a sample that resolves outside samples/ through a symlink is refused, one inside is fine") {
  const std::string outside = tiny_dataset("symlink_outside"), dir = dataset_listing("symlink", "shape5");
  fs::remove(sample_path(dir, "shape5"));
  fs::create_symlink(sample_path(outside, "shape4"), sample_path(dir, "shape5"));  // a valid sample elsewhere
  CHECK_THROWS_WITH_AS(load_split(dir, "train", 0),
                       doctest::Contains((dir + "/train.txt:2: sample 'shape5' resolves to " +
                                          fs::canonical(sample_path(outside, "shape4")).string() + ", outside " + dir +
                                          "/samples")
                                             .c_str()),
                       Error);
  fs::remove(sample_path(dir, "shape5"));
  fs::create_symlink("shape4.safetensors", sample_path(dir, "shape5"));  // relative, inside samples/
  CHECK(load_split(dir, "train", 0).size() == 3);
  // A sample file whose own name is a path: eval and reconstruct write files named after it.
  Sample s = load_sample(sample_path(dir, "shape0"));
  s.name = "../../escaped";
  save_sample(sample_path(dir, "shape0"), s);
  CHECK_THROWS_WITH_AS(load_sample(sample_path(dir, "shape0")),
                       doctest::Contains("shape0.safetensors: the sample's name holds '..'"), Error);
}

TEST_CASE("places: --out on a file or a read-only folder, --data without permission: one line, before any work") {
  const std::string data = tiny_dataset("places"), base = temp_dir("places");
  std::ofstream(base + "/file") << "x";
  check_one_line_failure(run_qloss(train_flags(data, base + "/file", 1)),
                         "qloss train: " + base + "/file: not a folder (a file of that name is in the way)");
  check_one_line_failure(run_qloss("prep --synthetic 2 --out " + base + "/file"), "qloss prep: " + base + "/file: not a folder");
  check_one_line_failure(run_qloss(train_flags(data, base + "/file/run", 1)),
                         "qloss train: " + base + "/file/run: cannot create the folder: ");

  // --data that cannot be read: as root, run qloss as nobody (root ignores permission bits), a copy
  // of it that nobody can reach wherever the checkout is.
  const NobodyBinary nobody = ::geteuid() == 0 ? binary_for_nobody() : NobodyBinary{QLOSS_BINARY, ""};
  if (nobody.path.empty()) {
    skip(nobody.why);  // this check only: the read-only folder's below still run
  } else {
    fs::permissions(data, fs::perms::none);
    const Ran unreadable = run_qloss(train_flags(data, base + "/run", 1), "", become_nobody, nobody.path);
    fs::permissions(data, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
    check_one_line_failure(unreadable, "qloss train: " + data + "/train.txt: cannot read: " + std::strerror(EACCES));
    CHECK_FALSE(fs::exists(base + "/run"));
  }

  // A read-only --out (tests/fault_env.h: EROFS as root, else EACCES).
  fs::create_directories(base + "/ro");
  const ReadOnlyFolder ro(base + "/ro");
  if (!ro.ok()) return skip(ro.why());
  const std::string reason = std::strerror(ro.error());
  check_one_line_failure(run_qloss(train_flags(data, base + "/ro", 1)),
                         "qloss train: " + base + "/ro: cannot write into the folder: cannot create '" + base +
                             "/ro/.lock': " + reason);
  check_one_line_failure(run_qloss(train_flags(data, base + "/ro/run", 1)),
                         "qloss train: " + base + "/ro/run: cannot create the folder: " + reason);
  check_one_line_failure(run_qloss("prep --synthetic 2 --out " + base + "/ro"), "qloss prep: " + base + "/ro: cannot write");
}

}  // namespace qloss::test
