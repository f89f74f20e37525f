// inject_nan.h: testing only (qloss train --inject-nan WHAT@STEP) — the one fault hook of a training
// step. Set before a step, it makes that step plant one NaN: in its reconstruction (so the loss is
// NaN), in the first parameter's gradient before Adam, or in the first parameter after Adam's
// update — to see each check stop training (tests/tools/test_robustness.cpp).
#pragma once

namespace qloss {

enum class InjectNan { None, Loss, Grad, Param };

void inject_nan_next_step(InjectNan what);

// The step at point `at`: when the planted fault is `at`, value[0] becomes NaN and the fault is
// spent. Returns whether it planted one.
bool plant_nan(InjectNan at, float* value);

}  // namespace qloss
