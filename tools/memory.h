// memory.h: resident memory of this process, from /proc/self/status (Linux).
#pragma once
#include <cstdint>

namespace qloss {

int64_t resident_bytes();       // VmRSS now
int64_t peak_resident_bytes();  // VmHWM, the high-water mark
void reset_peak_resident();     // start a new high-water mark (writes 5 to /proc/self/clear_refs)

}  // namespace qloss
