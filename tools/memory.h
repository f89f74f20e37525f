// memory.h: resident memory of this process, from /proc/self/status (Linux), and the memory it
// may still take before the kernel refuses it or kills it.
#pragma once
#include <cstdint>
#include <string>

namespace qloss {

int64_t resident_bytes();       // VmRSS now
int64_t peak_resident_bytes();  // VmHWM, the high-water mark
void reset_peak_resident();     // start a new high-water mark (writes 5 to /proc/self/clear_refs)

// The memory this process can still allocate: the smallest of /proc/meminfo's MemAvailable, the
// room left under its memory cgroup's limit (v2 memory.max − memory.current, or v1
// memory.limit_in_bytes − memory.usage_in_bytes, over the cgroup and its parents), the room left
// under RLIMIT_AS (its soft limit − VmSize) and under RLIMIT_DATA (− VmData), and `cap` when it
// is > 0 (a limit the user states, e.g. `qloss prep --max-memory`). A bound that cannot be read
// (no /proc, no cgroup limit, an unlimited rlimit) is left out; none at all gives INT64_MAX.
struct AvailableMemory {
  int64_t bytes = 0;
  std::string detail;  // each bound that was found, e.g. "MemAvailable 21.9 GB, RLIMIT_AS 1.0 GB of which 0.9 GB free"
};
AvailableMemory available_memory(int64_t cap = 0);

// A byte count for messages: "512 MB", "21.9 GB" (decimal units, 3 significant digits).
std::string format_bytes(int64_t bytes);

}  // namespace qloss
