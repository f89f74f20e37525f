// export_cmd.cpp: `qloss export` — a trained run's model alone, as a model folder other commands
// take in place of a run folder (data/models/lite is one).
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/io/file_bytes.h"
#include "nn/checkpoint.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/train/trained_model.h"

namespace qloss {

namespace fs = std::filesystem;

static const char* kExportUsage = "usage: qloss export RUN_DIR|CHECKPOINT --out DIR";

static const char* kExportHelp =
    "Write a trained model alone: its weights and BatchNorm statistics, without Adam's moments (a third\n"
    "of the checkpoint's size), into a model folder.\n\n%s\n\n"
    "  RUN_DIR|CHECKPOINT  a run folder of qloss train (its last.safetensors) or a checkpoint in one\n"
    "  --out DIR           the model folder: model.safetensors, config.json (the run's settings, which\n"
    "                      give the model) and metrics.csv (the run's curves, when it has them)\n\n"
    "Every command that takes a run folder takes a model folder: qloss eval, reconstruct, embed,\n"
    "nearest, interpolate; qloss train --init-from DIR starts a new run from its weights.\n"
    "model.safetensors keeps the checkpoint's epoch and global_step in its metadata.\n";

static int export_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kExportHelp, kExportUsage);
    return 0;
  }
  const std::string out = a.text("out", "");
  a.finish();
  if (a.positional().size() != 1) throw UsageError("give one run folder or checkpoint");
  if (out.empty()) throw UsageError("--out DIR is required (the model folder to write)");
  const TrainedModel t = load_trained(a.positional()[0]);
  const std::string& source = t.checkpoint;
  const fs::path run = fs::path(source).parent_path().empty() ? fs::path(".") : fs::path(source).parent_path();
  std::map<std::string, std::string> keep{{"qloss_version", QLOSS_VERSION}, {"exported_from", source}};
  for (const char* key : {"epoch", "global_step"})
    if (t.metadata.count(key)) keep[key] = t.metadata.at(key);
  fs::create_directories(out);
  save_checkpoint((fs::path(out) / "model.safetensors").string(), *t.model, nullptr, keep);
  write_file_atomically((fs::path(out) / "config.json").string(), read_file_bytes((run / "config.json").string()));
  if (fs::exists(run / "metrics.csv"))
    write_file_atomically((fs::path(out) / "metrics.csv").string(), read_file_bytes((run / "metrics.csv").string()));
  std::fprintf(stderr, "exported %s -> %s (model.safetensors, config.json%s)\n", source.c_str(), out.c_str(),
               fs::exists(run / "metrics.csv") ? ", metrics.csv" : "");
  return 0;
}

const Command kExportCommand{"export", kExportUsage, "a trained model alone (no optimiser state), as a model folder",
                             export_command};

}  // namespace qloss
