// inject_nan.h: testing only (qloss train --inject-nan WHAT@STEP) — the one fault hook of a training
// step. A NanFault alive around a step makes it plant one NaN: in its reconstruction (so the loss is
// NaN), in the first parameter's gradient before Adam, or in the first parameter after Adam's
// update — to see each check stop training (tests/tools/test_robustness.cpp).
#pragma once

namespace qloss {

enum class InjectNan { None, Loss, Grad, Param };

// Arms `what` for the step in its scope; at its end the fault is gone, whether the step planted it
// or threw first.
class NanFault {
 public:
  explicit NanFault(InjectNan what);
  ~NanFault();
  NanFault(const NanFault&) = delete;
  NanFault& operator=(const NanFault&) = delete;
};

// The step at point `at`: when the armed fault is `at`, value[0] becomes NaN and the fault is
// spent. Returns whether it planted one.
bool plant_nan(InjectNan at, float* value);

}  // namespace qloss
