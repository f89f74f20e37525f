// inject_nan.cpp: see inject_nan.h.
#include "tools/train/inject_nan.h"

#include <cmath>

namespace qloss {

static InjectNan g_fault = InjectNan::None;

NanFault::NanFault(InjectNan what) { g_fault = what; }
NanFault::~NanFault() { g_fault = InjectNan::None; }

bool plant_nan(InjectNan at, float* value) {
  if (g_fault != at || at == InjectNan::None) return false;
  value[0] = NAN;
  g_fault = InjectNan::None;
  return true;
}

}  // namespace qloss
