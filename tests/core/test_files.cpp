// test_files.cpp: writes that fail and folders two processes want (core/io/atomic_file.h,
// core/io/folder_lock.h).
//
// A write past the file-size limit (RLIMIT_FSIZE in a forked child, SIGXFSZ ignored: EFBIG) and a
// write into a full tmpfs (ENOSPC; root only) must fail naming the file and the reason and leave
// the old file as it was; a folder lock must refuse a second holder, be released by the kernel when
// its holder is killed, and refuse a folder that cannot be written.
#include <doctest/doctest.h>

#include <sys/file.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/io/folder_lock.h"
#include "tests/fault_env.h"
#include "tests/test_util.h"

namespace qloss::test {

namespace fs = std::filesystem;

static std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// In a child under `limit`: writes `bytes` bytes to path in pieces of `piece`, then commits.
// Exit 0 when that worked, 1 with the WriteError's message, 2 for any other exception.
static Ran write_in_child(const std::string& path, size_t bytes, size_t piece, int64_t limit) {
  return run_forked([&] {
    if (limit > 0) limit_file_size(limit);
    try {
      const std::string chunk(piece, 'x');
      AtomicFile f(path);
      for (size_t done = 0; done < bytes; done += piece) f.write(chunk.data(), std::min(piece, bytes - done));
      f.commit();
      return 0;
    } catch (const WriteError& e) {
      std::fputs(e.what(), stderr);
      return 1;
    } catch (const std::exception& e) {
      std::fputs(e.what(), stderr);
      return 2;
    }
  });
}

// The old file is still there with its bytes, and no temporary file is left.
static void check_old_file_intact(const std::string& path, const std::string& old) {
  CHECK(contents(path) == old);
  CHECK_FALSE(fs::exists(path + ".tmp"));
}

TEST_CASE("atomic file: a write over the file-size limit (EFBIG) names the file and the reason, the old file stays") {
  const std::string path = temp_dir("atomic_efbig") + "/x.bin";
  const std::string old = "the previous checkpoint";
  write_file_atomically(path, old);
  // One big write (fails in write()) and many small ones (fail when stdio flushes, or at commit).
  for (const size_t piece : {size_t(100000), size_t(1000), size_t(7)}) {
    CAPTURE(piece);
    const Ran r = write_in_child(path, 100000, piece, 16384);
    CHECK_MESSAGE(r.code == 1, r.output);
    CHECK_MESSAGE(r.output.find("cannot write '" + path + "': " + std::strerror(EFBIG)) != std::string::npos,
                  r.output);
    check_old_file_intact(path, old);
  }
  const Ran fits = write_in_child(path, 10000, 1000, 16384);  // the same write under the limit works
  CHECK_MESSAGE(fits.code == 0, fits.output);
  CHECK(contents(path) == std::string(10000, 'x'));
}

TEST_CASE("atomic file: a full file system (ENOSPC, a small tmpfs) names the file and the reason, the old file stays") {
  const std::string dir = temp_dir("atomic_enospc");
  Tmpfs disk(dir, 64 * 1024);
  if (!disk.ok()) return skip(disk.why());
  const std::string path = dir + "/x.bin", old(20000, 'o');
  write_file_atomically(path, old);
  for (const size_t piece : {size_t(200000), size_t(4096)}) {
    CAPTURE(piece);
    const Ran r = write_in_child(path, 200000, piece, 0);
    CHECK_MESSAGE(r.code == 1, r.output);
    CHECK_MESSAGE(r.output.find("cannot write '" + path + "': " + std::strerror(ENOSPC)) != std::string::npos,
                  r.output);
    check_old_file_intact(path, old);
  }
  REQUIRE(disk.resize(1024 * 1024));  // space again: the same write goes through
  const Ran r = write_in_child(path, 200000, 4096, 0);
  CHECK_MESSAGE(r.code == 0, r.output);
  CHECK(contents(path).size() == 200000);
}

TEST_CASE("folder lock: a second holder is refused until the first releases it") {
  const std::string dir = temp_dir("lock_twice") + "/run";
  {
    const FolderLock first(dir, true);
    CHECK(fs::is_directory(dir));
    CHECK_THROWS_WITH_AS(FolderLock(dir, false),
                         doctest::Contains((dir + ": in use by another qloss process (it holds '" + dir + "/.lock')").c_str()),
                         Error);
  }
  CHECK_NOTHROW(FolderLock(dir, false));
}

TEST_CASE("folder lock: the kernel releases the lock of a holder killed with SIGKILL") {
  const std::string dir = temp_dir("lock_killed");
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  std::fflush(nullptr);
  const pid_t holder = ::fork();
  REQUIRE(holder >= 0);
  if (holder == 0) {
    const FolderLock lock(dir, false);
    (void)!::write(ready[1], "1", 1);
    for (;;) ::pause();  // until killed: the destructor never runs
  }
  char c = 0;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  CHECK_THROWS_WITH_AS(FolderLock(dir, false), doctest::Contains("in use by another qloss process"), Error);
  ::kill(holder, SIGKILL);
  int status = 0;
  ::waitpid(holder, &status, 0);
  CHECK(WIFSIGNALED(status));
  CHECK(fs::exists(lock_file_path(dir)));  // the file stays; the lock on it does not
  CHECK_NOTHROW(FolderLock(dir, false));
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST_CASE("folder lock: a file in the folder's place, or a folder that cannot be written, is refused") {
  const std::string base = temp_dir("lock_places");
  std::ofstream(base + "/file") << "x";
  CHECK_THROWS_WITH_AS(FolderLock(base + "/file", true), doctest::Contains("file: not a folder"), Error);
  CHECK_THROWS_WITH_AS(FolderLock(base + "/file/run", true), doctest::Contains("cannot create the folder"), Error);
  CHECK_THROWS_WITH_AS(FolderLock(base + "/missing", false), doctest::Contains(std::strerror(ENOENT)), Error);
  fs::create_directories(base + "/ro");
  const ReadOnlyFolder ro(base + "/ro");
  if (!ro.ok()) return skip(ro.why());
  CHECK_THROWS_WITH_AS(FolderLock(base + "/ro", false),
                       doctest::Contains(("ro: cannot write into the folder: cannot create '" + base + "/ro/.lock': " +
                                          std::strerror(ro.error())).c_str()),
                       Error);
}

}  // namespace qloss::test
