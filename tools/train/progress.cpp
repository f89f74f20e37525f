// progress.cpp: drawing the bar and estimating the time left from the rate so far.
#include "tools/train/progress.h"

#include <unistd.h>

#include <cstdio>

namespace qloss {

std::string format_duration(double s) {
  char buf[32];
  const long t = long(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

Progress::Progress(int64_t total, std::string what)
    : total_(total), what_(std::move(what)), tty_(isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::line(int64_t done, const std::string& detail) const {
  const double t = elapsed(), frac = total_ > 0 ? double(done) / double(total_) : 1.0;
  // Strings appended, not "literal" + std::string: GCC 12 warns on that (-Wrestrict, a known false
  // alarm).
  std::string eta;
  if (done > 0 && done < total_) eta.append(" ETA ").append(format_duration(t / double(done) * double(total_ - done)));
  std::string bar;
  if (tty_) {
    const int width = 24, full = int(frac * width + 0.5);
    bar.append("[").append(size_t(full), '#').append(size_t(width - full), '.').append("] ");
  }
  char head[96];
  std::snprintf(head, sizeof head, "%s%lld/%lld %s (%s%s)", bar.c_str(), (long long)done, (long long)total_,
                what_.c_str(), format_duration(t).c_str(), eta.c_str());
  return std::string(head) + (detail.empty() ? "" : "  " + detail);
}

void Progress::update(int64_t done, const std::string& detail, int64_t every) {
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && done < total_) return;
    last_draw_ = now;
    std::fprintf(stderr, "\r\033[K%s", line(done, detail).c_str());
  } else if (every > 0 && (done % every == 0 || done == total_)) {
    std::fprintf(stderr, "%s\n", line(done, detail).c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& detail) {
  std::fprintf(stderr, tty_ ? "\r\033[K%s\n" : "%s\n", line(total_, detail).c_str());
  std::fflush(stderr);
}

}  // namespace qloss
