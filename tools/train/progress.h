// progress.h: progress on stderr for long work — a live bar on a terminal, plain lines otherwise.
#pragma once
#include <chrono>
#include <string>

namespace qloss {

class Progress {
 public:
  // `total` units of work (steps, files); `what` names them ("steps", "files").
  Progress(int64_t total, std::string what);
  // Done `done` of total; `detail` is shown after the bar (loss values, rates). On a terminal the
  // line is redrawn at most 10 times a second; elsewhere a line is printed every `every` units.
  void update(int64_t done, const std::string& detail, int64_t every = 1);
  void finish(const std::string& detail);  // the last line, always printed
  double elapsed() const;                   // seconds since construction

 private:
  std::string line(int64_t done, const std::string& detail) const;
  int64_t total_;
  std::string what_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

std::string format_duration(double seconds);  // "4m12s", "1h03m", "12s"

}  // namespace qloss
