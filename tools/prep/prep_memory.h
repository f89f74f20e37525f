// prep_memory.h: the memory `qloss prep` needs for a mesh file, estimated from its size and
// header before it is read, and the gate that refuses a mesh that cannot fit instead of letting
// the kernel kill the run.
//
// The estimate is from the triangles that geometry/mesh_counts.h finds: 240 bytes each (the peak,
// in simplification), or while the file is read the file itself (read whole into memory) and 100
// bytes each if that is more (an ASCII STL), plus 64 MB for the program. The rates are the peak
// resident memory measured per input triangle on meshes of 1 million triangles in each format
// (tools/prep/README.md), with a tenth more; they assume about one vertex per two triangles, as a closed
// mesh has (an STL whose corners do not weld has 6 times as many vertices, and needs more).
//
// The gate lets sources run in parallel only while their estimates fit in the memory that was
// available when the gate opened: a source that does not fit beside those in flight waits for
// them; one that does not fit in what is available when nothing else runs is refused, its
// reason naming the estimate and the available memory with each bound that set it.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "tools/memory.h"

namespace qloss {

// What preparing a source needs: the estimate in bytes and the counts it is from, for messages.
struct MemoryNeed {
  int64_t bytes = 0;
  std::string from;  // e.g. "1002528 triangles, 3007584 stored vertices, a 50.1 MB file"
};

// The estimated peak for preparing the mesh file at `path`; 0 bytes when the file cannot be
// counted (missing, unreadable, no mesh extension), so that its reader names the problem.
MemoryNeed prep_memory_need(const std::string& path);

// The rates of the estimate, in words, for --help.
std::string prep_memory_rates();

class MemoryGate {
 public:
  // room: measures what may still be allocated now (tools/memory.h's available_memory, or a test's
  // stand-in); called when the gate opens and whenever it is empty.
  explicit MemoryGate(std::function<AvailableMemory()> room);
  // Waits until need fits beside the sources in flight, then counts it in flight. Throws
  // qloss::Error naming `what` when need does not fit in what is available with nothing in flight.
  void enter(const MemoryNeed& need, const std::string& what);
  void leave(const MemoryNeed& need);

 private:
  std::function<AvailableMemory()> room_;
  int64_t budget_ = 0;    // available when the gate opened
  int64_t in_flight_ = 0; // the estimates of the sources entered and not left
  std::mutex mutex_;
  std::condition_variable changed_;
};

}  // namespace qloss
