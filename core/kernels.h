// kernels.h: which of the two tiers computes the model.
//
//   plain  the model as the papers write it, composed from core's primitive ops, and a
//          micrograd-style backward: what a reader follows (docs/READING.md).
//   fast   the same model through fused kernels (nn/fast/, core/fast/), each naming its plain
//          counterpart; tests hold the two tiers to one model (tests/tools/test_tiers.cpp).
// One setting for the process, chosen once before any work (`--kernels plain|fast`, default
// fast). Both are deterministic at any thread count; they agree to rounding, not bit for bit.
#pragma once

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

// The tier within a scope (tests; the plain layers inside edge_conv_plain).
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
