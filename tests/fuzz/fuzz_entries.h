// fuzz_entries.h: one entry function per file format, shared by the libFuzzer targets
// (fuzz_<format>.cpp) and the corpus replay test (replay_corpus.cpp).
//
// An entry parses the bytes as the format's reader does and returns normally, either because the
// file was accepted or because the reader threw qloss::Error. Everything else is a finding: a
// crash or sanitizer report, any other exception escaping (std::bad_alloc included), a hang, or an
// accepted file that breaks the reader's promise (a face index out of range, a non-finite
// coordinate, JSON that does not read back after writing) — those call std::abort.
#pragma once
#include <string_view>
#include <vector>

#include "nn/batchnorm.h"
#include "nn/layers.h"

namespace qloss::fuzz {

void obj(std::string_view bytes);          // geometry/read_obj.h
void ply(std::string_view bytes);          // geometry/read_ply.h
void off(std::string_view bytes);          // geometry/read_off.h
void stl(std::string_view bytes);          // geometry/read_stl.h
void safetensors(std::string_view bytes);  // core/io/safetensors.h, then nn/checkpoint.h into a small net
void sample(std::string_view bytes);       // tools/train/sample.h
void config(std::string_view bytes);       // core/io/json.h, then tools/train/trainer.h's config_from_json

// The net that `safetensors` loads checkpoints into: the smallest with every kind of state entry
// (parameters fc.weight, fc.bias, bn.weight, bn.bias; buffers bn.running_mean, bn.running_var;
// the counter bn.num_batches_tracked).
struct SmallNet : Module {
  Linear fc{3, 2};
  BatchNorm1d bn{2};
  SmallNet() {
    register_module("fc", fc);
    register_module("bn", bn);
  }
};

struct Target {
  const char* name;  // also the folder of its seeds: tests/fuzz/corpus/<name>/
  void (*entry)(std::string_view);
};

// Every target, in the order above.
const std::vector<Target>& targets();

}  // namespace qloss::fuzz
