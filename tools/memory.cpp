// memory.cpp: reading VmRSS / VmHWM (0 where /proc is not available), and the bounds of
// available_memory (see memory.h).
#include "tools/memory.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace qloss {

// The number after "key:" in a /proc file of "key: value kB" lines, in bytes; -1 when absent.
static int64_t proc_kib(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return std::stoll(line.substr(key.size() + 1)) * 1024;
  return -1;
}

int64_t resident_bytes() { return std::max<int64_t>(0, proc_kib("/proc/self/status", "VmRSS")); }
int64_t peak_resident_bytes() { return std::max<int64_t>(0, proc_kib("/proc/self/status", "VmHWM")); }
void reset_peak_resident() { std::ofstream("/proc/self/clear_refs") << "5"; }

std::string format_bytes(int64_t bytes) {
  char buf[32];
  if (bytes < 1000000)
    std::snprintf(buf, sizeof buf, "%.3g kB", double(bytes) / 1e3);
  else if (bytes < 1000000000)
    std::snprintf(buf, sizeof buf, "%.3g MB", double(bytes) / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.3g GB", double(bytes) / 1e9);
  return buf;
}

// A number in a cgroup file ("max", a missing file: -1).
static int64_t file_number(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return -1;
  try {
    return std::stoll(word);
  } catch (const std::exception&) {
    return -1;
  }
}

// The least room (limit − usage) under a memory limit of this process's cgroup or one of its
// parents; -1 when none has a limit. v1 reports "no limit" as a huge number, so limits of 2^60
// bytes or more count as none.
static int64_t cgroup_room() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  int64_t room = -1;
  while (std::getline(in, line)) {
    // "0::/path" (v2) or "N:memory:/path" (v1)
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1);
    const bool v2 = line.substr(0, a) == "0" && controllers.empty(), v1 = controllers == "memory";
    if (!v1 && !v2) continue;
    const std::string root = v2 ? "/sys/fs/cgroup" : "/sys/fs/cgroup/memory";
    const std::string limit_file = v2 ? "/memory.max" : "/memory.limit_in_bytes";
    const std::string usage_file = v2 ? "/memory.current" : "/memory.usage_in_bytes";
    for (std::string dir = line.substr(b + 1);; dir = dir.substr(0, dir.rfind('/'))) {
      const int64_t limit = file_number(root + dir + limit_file), usage = file_number(root + dir + usage_file);
      if (limit >= 0 && limit < (int64_t(1) << 60) && usage >= 0) {
        const int64_t left = std::max<int64_t>(0, limit - usage);
        room = room < 0 ? left : std::min(room, left);
      }
      if (dir.empty() || dir == "/") break;
    }
  }
  return room;
}

// The room under a soft rlimit given what the process already holds (status key); -1 when unlimited.
static int64_t rlimit_room(int resource, const char* status_key, int64_t& limit) {
  rlimit r{};
  if (getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return -1;
  limit = int64_t(std::min<rlim_t>(r.rlim_cur, rlim_t(std::numeric_limits<int64_t>::max())));
  return std::max<int64_t>(0, limit - std::max<int64_t>(0, proc_kib("/proc/self/status", status_key)));
}

AvailableMemory available_memory(int64_t cap) {
  AvailableMemory m;
  m.bytes = std::numeric_limits<int64_t>::max();
  std::vector<std::string> parts;
  auto bound = [&](int64_t bytes, const std::string& what) {
    if (bytes < 0) return;
    m.bytes = std::min(m.bytes, bytes);
    parts.push_back(what);
  };
  const int64_t meminfo = proc_kib("/proc/meminfo", "MemAvailable");
  bound(meminfo, "MemAvailable " + format_bytes(meminfo));
  const int64_t cgroup = cgroup_room();
  bound(cgroup, "cgroup limit with " + format_bytes(cgroup) + " free");
  int64_t limit = 0;
  const int64_t as = rlimit_room(RLIMIT_AS, "VmSize", limit);
  bound(as, "RLIMIT_AS " + format_bytes(limit) + " with " + format_bytes(as) + " free");
  const int64_t data = rlimit_room(RLIMIT_DATA, "VmData", limit);
  bound(data, "RLIMIT_DATA " + format_bytes(limit) + " with " + format_bytes(data) + " free");
  bound(cap > 0 ? cap : -1, "--max-memory " + format_bytes(cap));
  for (size_t i = 0; i < parts.size(); ++i) m.detail += (i ? ", " : "") + parts[i];
  if (parts.empty()) m.detail = "no limit found";
  return m;
}

}  // namespace qloss
