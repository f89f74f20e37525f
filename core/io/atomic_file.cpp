// atomic_file.cpp: temporary file, fsync, rename, fsync of the folder (see atomic_file.h).
#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/error.h"

namespace qloss {

// The number of this process's atomic writes so far, for QLOSS_TEST_CRASH=K:B.
static int64_t g_atomic_writes = 0;

// Throws WriteError with the parts of the message.
template <class... Args>
[[noreturn]] static void write_failed(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  throw WriteError(s.str());
}

AtomicFile::AtomicFile(const std::string& path) : path_(path), tmp_(path + ".tmp") {
  const int64_t index = ++g_atomic_writes;
  if (const char* spec = std::getenv("QLOSS_TEST_CRASH")) {
    char* rest = nullptr;
    const long long k = std::strtoll(spec, &rest, 10);
    if (k == index && rest && *rest == ':') {
      const std::string what = rest + 1, where = what.substr(0, what.find(':'));
      const std::string signal = where.size() < what.size() ? what.substr(where.size() + 1) : "KILL";
      crash_signal_ = signal == "TERM" ? SIGTERM : signal == "USR1" ? SIGUSR1 : signal == "INT" ? SIGINT : SIGKILL;
      if (where == "rename")
        crash_before_rename_ = true;
      else
        crash_after_ = std::strtoll(where.c_str(), nullptr, 10);
    }
  }
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) write_failed("cannot write '", path_, "': cannot create '", tmp_, "': ", std::strerror(errno));
  if (crash_after_ == 0) crash();
}

void AtomicFile::crash() {
  std::fflush(file_);
  std::raise(crash_signal_);  // SIGKILL does not return; a signal with a handler does, and the write goes on
  crash_after_ = -1;
  crash_before_rename_ = false;
}

AtomicFile::~AtomicFile() {
  if (!file_) return;
  std::fclose(file_);
  std::remove(tmp_.c_str());
}

void AtomicFile::write(const void* data, size_t bytes) {
  QLOSS_CHECK(file_, "cannot write '", path_, "': already committed");
  size_t before = 0;  // bytes written before QLOSS_TEST_CRASH's signal
  if (crash_after_ >= 0 && written_ + int64_t(bytes) >= crash_after_) {
    before = size_t(crash_after_ - written_);
    std::fwrite(data, 1, before, file_);
    written_ += int64_t(before);
    crash();
  }
  errno = 0;
  const size_t rest = bytes - before;
  if (rest > 0 && std::fwrite(static_cast<const char*>(data) + before, 1, rest, file_) != rest)
    write_failed("cannot write '", path_, "': ", std::strerror(errno ? errno : EIO));
  written_ += int64_t(rest);
}

void AtomicFile::commit() {
  QLOSS_CHECK(file_, "cannot write '", path_, "': already committed");
  errno = 0;
  bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const int err = errno;
  ok = std::fclose(file_) == 0 && ok;
  file_ = nullptr;
  if (!ok) {
    const int e = err ? err : errno;
    std::remove(tmp_.c_str());
    write_failed("cannot write '", path_, "': ", std::strerror(e ? e : EIO));
  }
  if (crash_before_rename_) crash();
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp_.c_str());
    write_failed("cannot write '", path_, "': cannot rename '", tmp_, "' over it: ", std::strerror(e));
  }
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) write_failed("cannot sync folder '", dir, "' after writing '", path_, "': ", std::strerror(errno));
  const bool synced = ::fsync(fd) == 0 || errno == EINVAL;  // EINVAL: the file system cannot sync folders
  const int sync_err = errno;
  ::close(fd);
  if (!synced) write_failed("cannot sync folder '", dir, "' after writing '", path_, "': ", std::strerror(sync_err));
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes.data(), bytes.size());
  f.commit();
}

}  // namespace qloss
