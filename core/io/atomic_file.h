// atomic_file.h: writing a file so that a crash at any moment leaves either the old file or the
// complete new one at its path, never a part of one.
//
// The bytes go to PATH.tmp; commit() flushes and fsyncs it, renames it over PATH, then fsyncs the
// folder (a rename is durable only once the folder's entry is on disk too). An AtomicFile
// destroyed without commit() removes PATH.tmp; a PATH.tmp left by a killed process is overwritten
// by the next write. Checkpoints, prepared samples, split lists and a run's CSV files are written
// this way.
//
// Every failure — the temporary file cannot be created (read-only folder, no permission), a write
// or the final flush fails (ENOSPC disk full, EFBIG over the file-size limit, EIO) — throws a
// WriteError naming PATH and the system's reason ("No space left on device"), and leaves PATH as
// it was: the old file intact, no PATH.tmp behind.
//
// Testing only: the environment variable QLOSS_TEST_CRASH=K:B makes the process kill itself with
// SIGKILL during its K-th atomic write (counted from 1) once B bytes of it are written (flushed
// first, so PATH.tmp holds them as a real crash would leave it); K:rename kills it after PATH.tmp
// is complete and synced, just before the rename. K:B:SIG or K:rename:SIG (SIG one of TERM, USR1,
// INT) sends that signal instead at that point; when a handler returns from it (qloss train's:
// a stop after the next step), the write goes on. tests/tools/test_robustness.cpp uses them.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "core/error.h"

namespace qloss {

// A file could not be written: the fault of the place written to (full, read-only, failing), not of
// the data, so a batch job stops at it rather than carrying on (tools/prep/prep_pipeline.cpp).
struct WriteError : Error {
  using Error::Error;
};

class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);  // creates PATH.tmp; throws WriteError naming PATH
  ~AtomicFile();                                 // without commit(): removes PATH.tmp
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);  // throws WriteError naming PATH (disk full, ...)
  void commit();                               // PATH.tmp becomes PATH, durably

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  int64_t written_ = 0;
  int64_t crash_after_ = -1;  // QLOSS_TEST_CRASH: kill after this many bytes (-1: never)
  bool crash_before_rename_ = false;
  int crash_signal_ = 0;  // QLOSS_TEST_CRASH's: SIGKILL unless it names another
  void crash();           // flushes PATH.tmp and sends crash_signal_
};

// The whole file in one call: AtomicFile(path), write(bytes), commit().
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace qloss
