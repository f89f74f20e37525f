// prep_summary.cpp: the closing report of `qloss prep` and its exit code (see prep_pipeline.h).
#include <map>

#include "tools/prep/prep_pipeline.h"
#include "tools/train/progress.h"

namespace qloss {

static bool starts_with(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

std::string prep_summary(const PrepResult& r, const std::vector<std::string>& problems) {
  constexpr size_t kListed = 20;  // failures named one by one; the manifest has the rest
  int64_t components = 0, kept = 0, skipped = 0, failed_sources = 0;
  std::map<std::string, int64_t> dropped;  // reason -> count
  std::vector<std::string> failures;       // "source[ component c]: reason"
  for (const PrepRow& row : r.rows) {
    if (starts_with(row.status, "failed:")) {
      const std::string reason = row.status.substr(7);
      if (row.component >= 0)
        failures.push_back(row.source + " component " + std::to_string(row.component) + ": " + reason);
      else  // the readers' messages name the file already
        failures.push_back(reason.find(row.source) == std::string::npos ? row.source + ": " + reason : reason);
    }
    if (row.component < 0) {
      failed_sources += starts_with(row.status, "failed:");
      if (starts_with(row.status, "dropped:")) ++dropped[row.status.substr(8)];
      continue;
    }
    ++components;
    kept += row.status == "kept";
    skipped += row.skipped;
    if (starts_with(row.status, "dropped:")) ++dropped[row.status.substr(8)];
  }
  int64_t dropped_total = 0;
  std::string by_reason;
  for (const auto& [reason, n] : dropped) {
    dropped_total += n;
    by_reason += (by_reason.empty() ? "" : ", ") + std::to_string(n) + " " + reason;
  }
  std::string s = "prep: " + std::to_string(r.sources - failed_sources) + " of " + std::to_string(r.sources) +
                  " meshes read" + (failed_sources > 0 ? " (" + std::to_string(failed_sources) + " failed)" : "") +
                  " in " + format_duration(r.seconds) + "; " + std::to_string(components) +
                  " components: " + std::to_string(kept) + " kept";
  if (skipped > 0) s += " (" + std::to_string(skipped) + " skipped (already prepared))";
  s += ", " + std::to_string(dropped_total) + " dropped, " +
       std::to_string(int64_t(failures.size()) - failed_sources) + " failed\n";
  if (!by_reason.empty()) s += "  dropped: " + by_reason + "\n";
  for (size_t i = 0; i < failures.size() && i < kListed; ++i) s += "  failed: " + failures[i] + "\n";
  if (failures.size() > kListed)
    s += "  ... and " + std::to_string(failures.size() - kListed) + " more failures (see manifest.tsv)\n";
  for (const std::string& p : problems) s += "  warning: " + p + "\n";
  s += "  split: " + std::to_string(r.train.size()) + " train, " + std::to_string(r.test.size()) + " test -> " + r.dir +
       "/{train,test}.txt, manifest.tsv\n";
  if (kept == 0) s += "  nothing usable came out: no component was kept\n";
  return s;
}

int prep_exit_code(const PrepResult& r) { return (r.train.empty() && r.test.empty()) || r.named_failed ? 1 : 0; }

}  // namespace qloss
