// prep_memory.cpp: the estimate and the gate (see prep_memory.h).
#include "tools/prep/prep_memory.h"

#include <algorithm>

#include "core/error.h"
#include "geometry/mesh_counts.h"

namespace qloss {
namespace {

// Peak resident bytes per input triangle, measured on meshes of 1 million triangles and half a
// million vertices in each format (216-218, in simplification; while reading, the file and 45-60
// more), with a tenth more for safety (tools/prep/README.md).
constexpr int64_t kBytesPerTriangle = 240;
constexpr int64_t kReadBytesPerTriangle = 100;  // beside the file, while it is read
constexpr int64_t kProgramBytes = 64000000;     // the program, its threads and small buffers

std::string megabytes(int64_t bytes) {
  return std::to_string((bytes + 500000) / 1000000) + " MB";
}

}  // namespace

std::string prep_memory_rates() {
  return std::to_string(kBytesPerTriangle) + " bytes per triangle plus " + megabytes(kProgramBytes) +
         " (while the file is read: its size and\n  " + std::to_string(kReadBytesPerTriangle) +
         " bytes per triangle, if that is more)";
}

MemoryNeed prep_memory_need(const std::string& path) {
  MeshCounts c;
  try {
    c = mesh_counts(path);
  } catch (const Error&) {  // missing, unreadable, no mesh extension: the reader names the problem
    return {};
  }
  MemoryNeed need;
  const int64_t triangles = int64_t(c.triangles);
  need.bytes = kProgramBytes + std::max(kBytesPerTriangle * triangles, int64_t(c.file_bytes) + kReadBytesPerTriangle * triangles);
  need.from = std::to_string(c.triangles) + " triangles, " + std::to_string(c.vertices) + " stored vertices, a " +
              megabytes(int64_t(c.file_bytes)) + " file";
  return need;
}

MemoryGate::MemoryGate(std::function<AvailableMemory()> room) : room_(std::move(room)), budget_(room_().bytes) {}

void MemoryGate::enter(const MemoryNeed& need, const std::string& what) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return in_flight_ == 0 || in_flight_ + need.bytes <= budget_; });
  if (in_flight_ == 0) {
    const AvailableMemory now = room_();
    QLOSS_CHECK(need.bytes <= now.bytes, what, ": needs about ", megabytes(need.bytes), " of memory to prepare (",
                need.from, "), more than the ", megabytes(now.bytes), " available (", now.detail,
                "): refused before reading it (prepare it on a machine with more memory, or raise the limit)");
  }
  in_flight_ += need.bytes;
}

void MemoryGate::leave(const MemoryNeed& need) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    in_flight_ -= need.bytes;
  }
  changed_.notify_all();
}

}  // namespace qloss
