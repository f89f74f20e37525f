// kernels.h: which of the two tiers computes the model.
//
//   plain  the model as the papers write it, composed from core's primitive ops — each op a
//          forward with its derivative rule beside it — and a micrograd-style backward: what a
//          reader follows (docs/READING.md).
//   fast   the same model through fused kernels (nn/fast/, core/fast/): EdgeConv without the
//          edge tensor, BN folded into the convs, patches one per thread, Adam inside the reverse
//          sweep. Each fused kernel names its plain counterpart, and tests hold the two tiers to
//          one model (tests/nn/test_tiers.cpp).
//
// One setting for the process, chosen once before any work (`--kernels plain|fast`, default
// fast); both tiers are deterministic: the same seed, binary and tier give the same bits at any
// thread count. The two tiers agree to rounding, not bit for bit.
#pragma once
#include <string>

namespace qloss {

enum class Kernels { plain, fast };

inline Kernels& kernels_setting() {
  static Kernels k = Kernels::fast;
  return k;
}
inline Kernels kernels() { return kernels_setting(); }
inline bool plain_kernels() { return kernels() == Kernels::plain; }
inline void set_kernels(Kernels k) { kernels_setting() = k; }
inline const char* kernels_name(Kernels k) { return k == Kernels::plain ? "plain" : "fast"; }

// "plain" or "fast"; anything else is an error naming the flag's choices (core/error.h's UsageError
// is not reachable from here: the caller reports `false`).
inline bool parse_kernels(const std::string& text, Kernels& out) {
  if (text == "plain") out = Kernels::plain;
  else if (text == "fast") out = Kernels::fast;
  else return false;
  return true;
}

// Tests: the tier within a scope.
class KernelsScope {
 public:
  explicit KernelsScope(Kernels k) : previous_(kernels()) { set_kernels(k); }
  ~KernelsScope() { set_kernels(previous_); }
  KernelsScope(const KernelsScope&) = delete;
  KernelsScope& operator=(const KernelsScope&) = delete;

 private:
  Kernels previous_;
};

}  // namespace qloss
