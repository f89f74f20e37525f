// run_records.cpp: loss sums, metrics.csv rows and the progress line's text (run_records.h).
#include "tools/train/run_records.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace qloss {

void LossSums::add(const LossValues& v, double weight_of_total, int64_t samples) {
  if (sum.empty()) sum.assign(v.terms.size() + 1, 0.0);
  sum[0] += weight_of_total * double(samples);
  for (size_t i = 0; i < v.terms.size(); ++i) sum[i + 1] += double(v.terms[i].second) * double(samples);
  count += double(samples);
}

double LossSums::mean(size_t i) const { return count > 0 ? sum[i] / count : std::nan(""); }

std::string exact(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

std::string LossSums::encode() const {
  std::string s = exact(count);
  for (double x : sum) s.append(" ").append(exact(x));  // not " " + ...: GCC 12's -Wrestrict false alarm
  return s;
}

LossSums LossSums::decode(const std::string& text) {
  std::istringstream in(text);
  LossSums l;
  std::string word;
  if (in >> word) l.count = std::strtod(word.c_str(), nullptr);
  while (in >> word) l.sum.push_back(std::strtod(word.c_str(), nullptr));
  return l;
}

std::string csv_header(const LossWeights& w) {
  std::vector<std::string> terms;
  for (const auto& [name, weight] : std::vector<std::pair<std::string, double>>{
           {"chamfer", w.chamfer}, {"quadric", w.quadric}, {"surface", w.surface}, {"normal", w.normal}, {"l1", w.l1}})
    if (weight != 0.0) terms.push_back(name);
  std::string h = "epoch,lr";
  for (const char* split : {"train", "test"}) {
    h += std::string(",") + split + "_loss";
    for (const std::string& t : terms) h += std::string(",") + split + "_" + t;
  }
  return h + "\n";
}

static std::string csv_values(const LossSums& s, size_t terms) {
  std::string out;
  char buf[32];
  for (size_t i = 0; i <= terms; ++i) {
    std::snprintf(buf, sizeof buf, ",%.9g", s.count > 0 ? s.mean(i) : std::nan(""));
    out += s.count > 0 ? buf : ",";
  }
  return out;
}

std::string metrics_row(int64_t epoch, double lr, const LossSums& train, const LossSums& test) {
  char head[48];
  std::snprintf(head, sizeof head, "%lld,%.9g", (long long)epoch, lr);
  return head + csv_values(train, train.sum.size() - 1) + csv_values(test, train.sum.size() - 1) + "\n";
}

std::string timing_row(int64_t epoch, double seconds, double shapes) {
  char row[96];
  std::snprintf(row, sizeof row, "%lld,%.3f,%.2f\n", (long long)epoch, seconds, shapes / seconds);
  return row;
}

std::string first_rows(const std::filesystem::path& path, int64_t rows, const std::string& header, bool strict) {
  std::ifstream in(path);
  std::string text = header, line;
  int64_t kept = 0;
  if (in) std::getline(in, line);  // the header, as written
  while (kept < rows && std::getline(in, line)) {
    text += line + "\n";
    ++kept;
  }
  QLOSS_CHECK(!strict || kept == rows, path.string(), ": has ", kept, " epochs, but last.safetensors is at epoch ", rows,
              " (was the file edited?)");
  return text;
}

std::string loss_text(const LossSums& s, const LossValues& names) {
  std::string out;
  char buf[64];
  for (size_t i = 0; i < names.terms.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%s %.5g", i ? " " : "", names.terms[i].first.c_str(), s.mean(i + 1));
    out += buf;
  }
  return out;
}

}  // namespace qloss
