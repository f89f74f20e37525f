// checkpoint.h: a model (and optionally its Adam state) in one safetensors file.
//
// Tensor names are the model's state_dict names (parameters and buffers F32, num_batches_tracked
// I64 scalars), so the file loads into the mirrored PyTorch model:
//   state = {k: torch.from_numpy(v) for k, v in safetensors.numpy.load_file(path).items()
//            if not k.startswith("optimizer.")}
//   model.load_state_dict(state)
// The optimiser's moments are stored as "optimizer.exp_avg.<param>" and
// "optimizer.exp_avg_sq.<param>", its step count in the metadata "optimizer.steps". Any other
// training state (epoch, RNG state, settings) travels as metadata strings given by the caller.
// Files are written atomically (temporary file, fsync, rename) with a checksum.
#pragma once
#include <map>
#include <string>

#include "core/io/safetensors.h"
#include "nn/adam.h"
#include "nn/module.h"

namespace qloss {

void save_checkpoint(const std::string& path, const Module& model, const Adam* optimizer,
                     const std::map<std::string, std::string>& metadata);

// Loads every model tensor, checking that the file has exactly the model's tensors with the same
// shapes and dtypes (an error names the first tensor that differs). With an optimiser, its state
// must be in the file too. Returns the file's metadata.
std::map<std::string, std::string> load_checkpoint(const std::string& path, Module& model, Adam* optimizer);

// The same from a file already parsed (parse_safetensors); `what` names it in errors.
std::map<std::string, std::string> load_checkpoint(const SafetensorsFile& file, const std::string& what,
                                                   Module& model, Adam* optimizer);

}  // namespace qloss
