// eval_record.h: what a row's evaluation on a test block was computed from, so that a rerun of
// `qloss experiment table1` with nothing retrained reuses it instead of evaluating again.
//
// rows/<id>/eval_<block>/source.json, written after eval.csv and eval.md, records:
//   checkpoint   the file evaluated: its name, size, metadata epoch and global_step (tools/train/
//                trainer.cpp's save) and the CRC-32 of its header and data that it carries
//                (qloss.checksum, core/io/safetensors.h; verified whenever the model is loaded), or for
//                a file without one the CRC-32 of its bytes
//   block        the test folder, its number of shapes and the CRC-32 of the shapes as loaded
//                (names, V and F in order: each shape's index is also its evaluation seed)
//   settings     what else changes the numbers: the sharp-edge angle and spacing, the model's
//                output points, the qloss version
//   eval_csv     the size and CRC-32 of the eval.csv it vouches for
// An evaluation is reused only when source.json is, byte for byte, the record the current
// checkpoint, block, settings and eval.csv give: a missing, stale, edited or truncated record, or
// an eval.csv changed since, means evaluating again (never a wrong reuse, at worst a needless
// evaluation). The qloss version is the project's (CMake's PROJECT_VERSION), not the build's: a
// change to tools/train/evaluate.cpp's numbers should come with a new version.
#pragma once
#include <string>
#include <vector>

#include "core/io/json.h"
#include "tools/train/sample.h"

namespace qloss {

// The inputs of one evaluation: the checkpoint file (its header read here; load the model from it
// first, which verifies the checksum), the block folder and its loaded shapes, and the settings.
Json evaluation_inputs(const std::string& checkpoint, const std::string& block_dir, const std::vector<Sample>& shapes,
                       double sharp_angle_deg, double sharp_spacing, int64_t points);

// "epoch E, step S" of inputs' checkpoint, for messages.
std::string checkpoint_position(const Json& inputs);

// True when dir/source.json records exactly these inputs and the dir/eval.csv that is there.
bool evaluation_is_current(const std::string& dir, const Json& inputs);

// Writes dir/source.json for these inputs and the dir/eval.csv that is there (call it after
// write_evaluation).
void write_evaluation_record(const std::string& dir, const Json& inputs);

}  // namespace qloss
