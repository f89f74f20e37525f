// folder_lock.h: one writer per folder — an advisory lock on FOLDER/.lock.
//
// `qloss train` holds its run folder and `qloss prep` its dataset folder this way for as long as
// they run, so a second process started on the same folder (a second --resume, the same --out
// twice, two preps) refuses at once instead of interleaving its files with the first's. The lock
// is flock(2) on the open lock file: the kernel releases it when the holder's file is closed,
// including when the process dies (SIGKILL, a crash), so there is never a stale lock to remove by
// hand; the empty .lock file itself stays and means nothing on its own. Opening the lock file for
// writing is also the first write into the folder, so a folder that cannot be written (read-only,
// no permission, a file in its place) is refused here, before any work.
#pragma once
#include <string>

namespace qloss {

class FolderLock {
 public:
  // Locks DIR (created first, with its parents, when `create`). Throws Error naming DIR when it
  // cannot be created or written, or when another process holds its lock.
  FolderLock(const std::string& dir, bool create);
  ~FolderLock();  // releases the lock
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// The lock file of DIR: DIR/.lock.
std::string lock_file_path(const std::string& dir);

}  // namespace qloss
