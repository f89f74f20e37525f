// file_bytes.cpp: whole-file reads and writes (see file_bytes.h).
#include "core/io/file_bytes.h"

#include <filesystem>
#include <fstream>
#include <system_error>

#include "core/io/atomic_file.h"
#include "core/error.h"

namespace qloss {

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  QLOSS_CHECK(std::filesystem::exists(status), path, ": no such file");
  QLOSS_CHECK(!std::filesystem::is_directory(status), path, ": expected a file, found a directory");
  // Devices and pipes have no size and may never end: refuse them rather than read forever.
  QLOSS_CHECK(std::filesystem::is_regular_file(status), path, ": expected a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  QLOSS_CHECK(!ec, path, ": cannot read the file size: ", ec.message());
  QLOSS_CHECK(size > 0, path, ": the file is empty");
  std::ifstream in(path, std::ios::binary);
  QLOSS_CHECK(in, path, ": cannot open the file for reading");
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  QLOSS_CHECK(in.gcount() == static_cast<std::streamsize>(size), path, ": read error: expected ",
              size, " bytes, got ", in.gcount());
  return bytes;
}

void write_file_bytes(const std::string& path, const std::string& bytes) { write_file_atomically(path, bytes); }

}  // namespace qloss
