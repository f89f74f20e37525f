// folder_lock.cpp: flock(2) on FOLDER/.lock (see folder_lock.h).
#include "core/io/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "core/error.h"

namespace qloss {

namespace fs = std::filesystem;

std::string lock_file_path(const std::string& dir) { return (fs::path(dir) / ".lock").string(); }

FolderLock::FolderLock(const std::string& dir, bool create) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  QLOSS_CHECK(!fs::exists(status) || fs::is_directory(status), dir, ": not a folder (a file of that name is in the way)");
  if (create && !fs::exists(status)) {
    fs::create_directories(dir, ec);
    QLOSS_CHECK(!ec, dir, ": cannot create the folder: ", ec.message());
  }
  const std::string path = lock_file_path(dir);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  QLOSS_CHECK(fd_ >= 0, dir, ": cannot write into the folder: cannot create '", path, "': ", std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) return;
  const int err = errno;
  ::close(fd_);
  fd_ = -1;
  QLOSS_CHECK(err != EWOULDBLOCK, dir, ": in use by another qloss process (it holds '", path,
              "'); wait until it ends, or choose another folder");
  fail(dir, ": cannot lock '", path, "': ", std::strerror(err));
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the only descriptor releases the lock
}

}  // namespace qloss
