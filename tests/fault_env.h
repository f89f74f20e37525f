// fault_env.h: places where writing fails, for the reliability tests — child processes with a
// file-size limit or without root, a tiny tmpfs, a read-only bind mount.
//
// run_forked(body) runs body in a forked child and returns its exit code and everything it wrote
// to stdout / stderr; run_shell(command, prepare) runs `sh -c command` that way after prepare()
// ran in the child (limit_file_size, become_nobody). Tmpfs and ReadOnlyBind mount with mount(2),
// which needs root (CAP_SYS_ADMIN): when it is refused, ok() is false and why() says why, for the
// test to skip with; they unmount when destroyed.
#pragma once
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace qloss::test {

struct Ran {
  int code;            // the exit code; 128 + the signal when a signal ended it (as the shell reports it)
  std::string output;  // stdout and stderr
};

// Runs body() in a forked child with stdout and stderr going to a pipe; the child exits with
// body()'s value (_exit: no static destructors, so the parent's temporary folders stay).
inline Ran run_forked(const std::function<int()>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return {-1, std::string("pipe: ") + std::strerror(errno)};
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return {-1, std::string("fork: ") + std::strerror(errno)};
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[1]);
    int code = 125;
    try {
      code = body();
    } catch (const std::exception& e) {
      const std::string m = std::string("uncaught: ") + e.what() + "\n";
      (void)!::write(2, m.data(), m.size());
    }
    std::fflush(nullptr);
    ::_exit(code);
  }
  ::close(fds[1]);
  Ran r{0, ""};
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    r.output.append(buf, size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Runs `sh -c command` in a forked child after prepare() (if any) ran in it.
// `s` as one word of a sh command line, whatever it holds (spaces, quotes): a path of the
// checkout's, which may be anywhere ("/root/my clone/build/qloss").
inline std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline Ran run_shell(const std::string& command, const std::function<void()>& prepare = {}) {
  return run_forked([&] {
    if (prepare) prepare();
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    return 127;
  });
}

// In a child: no file may grow past `bytes`, and a write that would fails with EFBIG (SIGXFSZ,
// which would kill the process instead, is ignored; exec keeps it ignored).
inline void limit_file_size(int64_t bytes) {
  const rlimit limit{rlim_t(bytes), rlim_t(bytes)};
  ::setrlimit(RLIMIT_FSIZE, &limit);
  ::signal(SIGXFSZ, SIG_IGN);
}

// In a child of root: drop to the user and group nobody (65534), for whom permission bits count,
// in the folder / (the test's own folder may be one nobody cannot enter). Programs run after it
// must be where nobody can reach them: the checkout may sit under a folder of mode 700 (/root),
// so tests run a copy (tests/tools/run_qloss.h, binary_for_nobody).
inline void become_nobody() {
  if (::geteuid() != 0) return;
  if (::chdir("/") != 0 || ::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(126);
}

// A tmpfs of `bytes` on the existing folder `dir`.
class Tmpfs {
 public:
  Tmpfs(const std::string& dir, int64_t bytes) : dir_(dir) {
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, ("size=" + std::to_string(bytes)).c_str()) == 0)
      mounted_ = true;
    else
      why_ = "cannot mount a tmpfs on " + dir + ": " + std::strerror(errno) + " (needs root)";
  }
  ~Tmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
  bool resize(int64_t bytes) {  // "the disk has space again"
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, ("size=" + std::to_string(bytes)).c_str()) == 0;
  }
  bool ok() const { return mounted_; }
  const std::string& why() const { return why_; }

 private:
  std::string dir_, why_;
  bool mounted_ = false;
};

// The existing folder `dir` made read-only for everyone, root included (EROFS), by bind-mounting
// it read-only onto itself.
class ReadOnlyBind {
 public:
  explicit ReadOnlyBind(const std::string& dir) : dir_(dir) {
    if (::mount(dir.c_str(), dir.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      why_ = "cannot bind-mount " + dir + ": " + std::strerror(errno) + " (needs root)";
      return;
    }
    mounted_ = true;
    if (::mount(nullptr, dir.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) != 0) {
      why_ = "cannot make the bind mount of " + dir + " read-only: " + std::strerror(errno);
      readonly_ = false;
    }
  }
  ~ReadOnlyBind() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  ReadOnlyBind(const ReadOnlyBind&) = delete;
  ReadOnlyBind& operator=(const ReadOnlyBind&) = delete;
  bool ok() const { return mounted_ && readonly_; }
  const std::string& why() const { return why_; }

 private:
  std::string dir_, why_;
  bool mounted_ = false, readonly_ = true;
};

// A folder that nobody, this process included, can write into: a read-only bind mount as root
// (root ignores permission bits), else the owner's permission bits without write (restored when
// destroyed). ok() and why() as ReadOnlyBind's; error() is what a write there fails with.
class ReadOnlyFolder {
 public:
  explicit ReadOnlyFolder(const std::string& dir) : dir_(dir) {
    if (::geteuid() == 0)
      bind_ = std::make_unique<ReadOnlyBind>(dir);
    else
      std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  }
  ~ReadOnlyFolder() {
    if (!bind_) std::filesystem::permissions(dir_, std::filesystem::perms::owner_all);
  }
  ReadOnlyFolder(const ReadOnlyFolder&) = delete;
  ReadOnlyFolder& operator=(const ReadOnlyFolder&) = delete;
  bool ok() const { return !bind_ || bind_->ok(); }
  std::string why() const { return bind_ ? bind_->why() : std::string(); }
  int error() const { return bind_ ? EROFS : EACCES; }

 private:
  std::string dir_;
  std::unique_ptr<ReadOnlyBind> bind_;
};

}  // namespace qloss::test
