// file_bytes.h: whole files in and out of memory, with the checks every reader and writer needs.
//
// Readers parse from memory: a file is read once, its size is known before any count in it is
// trusted, and a count that the remaining bytes cannot hold is refused before anything is
// allocated for it.
#pragma once
#include <string>

namespace qloss {

// Returns the bytes of the file at `path`. Fails, naming the file, when it does not exist, is a
// directory, cannot be read, or is empty.
std::string read_file_bytes(const std::string& path);

// Writes `bytes` to the file at `path`, replacing it atomically (core/io/atomic_file.h). Fails with a
// WriteError naming the file and the system's reason (disk full, read-only, ...), leaving the old
// file as it was.
void write_file_bytes(const std::string& path, const std::string& bytes);

}  // namespace qloss
