// prep_split.cpp: FNV-1a names and the split by hashed name (see prep_split.h).
#include "tools/prep/prep_split.h"

#include <algorithm>
#include <utility>

#include "core/rng.h"

namespace qloss {

uint64_t fnv1a64(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string sanitize_name(const std::string& text) {
  std::string out = text.empty() ? "_" : text;
  for (size_t i = 0; i < out.size(); ++i) {
    char& c = out[i];
    // A '.' right after a '.' becomes '_' too: ".." has no place in a name (tools/train/sample.h).
    const bool dot = c == '.' && (i == 0 || out[i - 1] != '.');
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || dot ||
                    c == '_' || c == '-';
    if (!ok) c = '_';
  }
  return out;
}

// u in [0, 1) for a name (see prep_split.h).
static double split_draw(const std::string& name, uint64_t seed) {
  return double(splitmix64(fnv1a64(name) ^ splitmix64(seed)) >> 11) / 9007199254740992.0;  // 53 bits / 2^53
}

void split_train_test(const std::vector<std::string>& names, double test_fraction, uint64_t seed,
                      std::vector<std::string>& train, std::vector<std::string>& test) {
  std::vector<std::pair<double, std::string>> drawn;  // (u, name), sorted: test samples come first
  for (const std::string& name : names) drawn.emplace_back(split_draw(name, seed), name);
  std::sort(drawn.begin(), drawn.end());
  const size_t n = drawn.size();
  size_t k = 0;  // the k lowest draws are the test split
  while (k < n && drawn[k].first < test_fraction) ++k;
  const size_t k_min = n >= 2 && test_fraction > 0.0 ? 1 : 0, k_max = n >= 3 ? n - 2 : (n == 2 ? 1 : 0);
  k = std::clamp(k, k_min, k_max);
  test.clear();
  train.clear();
  for (size_t i = 0; i < n; ++i) (i < k ? test : train).push_back(drawn[i].second);
  std::sort(train.begin(), train.end());
  std::sort(test.begin(), test.end());
}

}  // namespace qloss
