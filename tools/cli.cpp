// cli.cpp: parsing "--name value" words and checking numbers and ranges.
#include "tools/cli.h"

#include <cmath>
#include <sstream>

namespace qloss {

static std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string w = argv[i];
    if (w == "-h" || w == "--help") {
      help_ = true;
    } else if (w.rfind("--", 0) == 0 && w.size() > 2) {
      const size_t eq = w.find('=');
      const std::string name = w.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      if (values_.count(name)) throw UsageError("option --" + name + " given twice");
      if (eq != std::string::npos) {
        values_[name] = w.substr(eq + 1);
      } else if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
        values_[name] = argv[++i];
      } else {
        values_[name] = "";
      }
    } else if (w.size() > 1 && w[0] == '-' && !std::isdigit(static_cast<unsigned char>(w[1]))) {
      throw UsageError("unknown option '" + w + "'");
    } else {
      positional_.push_back(w);
    }
  }
}

bool Args::flag(const std::string& name) {
  auto it = values_.find(name);
  if (it == values_.end()) return false;
  used_[name] = true;
  if (!it->second.empty()) {
    // "--flag word": the word was taken as the flag's value; give it back as a positional.
    positional_.push_back(it->second);
    it->second.clear();
  }
  return true;
}

std::string Args::text(const std::string& name, const std::string& fallback) {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  used_[name] = true;
  if (it->second.empty()) throw UsageError("option --" + name + " needs a value");
  return it->second;
}

int64_t Args::integer(const std::string& name, int64_t fallback, int64_t lo, int64_t hi) {
  if (!has(name)) return fallback;
  const std::string v = text(name, "");
  size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size()) throw UsageError("--" + name + " must be a whole number, got '" + v + "'");
  if (x < lo || x > hi)
    throw UsageError("--" + name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v);
  return x;
}

double Args::real(const std::string& name, double fallback, double lo, double hi) {
  if (!has(name)) return fallback;
  const std::string v = text(name, "");
  size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || !std::isfinite(x)) throw UsageError("--" + name + " must be a number, got '" + v + "'");
  if (x < lo || x > hi) throw UsageError("--" + name + " must be in " + range_text(lo, hi) + ", got " + v);
  return x;
}

void Args::finish() const {
  for (const auto& [name, value] : values_)
    if (!used_.count(name)) throw UsageError("unknown option '--" + name + "'");
}

Kernels kernels_flag(Args& a) {
  const std::string text = a.text("kernels", "fast");
  if (text != "plain" && text != "fast") throw UsageError("--kernels must be plain or fast, got '" + text + "'");
  return text == "plain" ? Kernels::plain : Kernels::fast;
}

std::vector<std::string> comma_list(const std::string& text, const char* flag) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (out.back().empty()) throw UsageError(std::string("--") + flag + ": empty folder name in '" + text + "'");
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

}  // namespace qloss
