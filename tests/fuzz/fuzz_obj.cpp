// fuzz_obj.cpp: the libFuzzer target for the obj reader (see fuzz_entries.h and README.md).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  qloss::fuzz::obj({reinterpret_cast<const char*>(data), size});
  return 0;
}
