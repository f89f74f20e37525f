// prep.cpp: `qloss prep` — turn CAD meshes (or generated parts) into a training dataset folder.
//
// The flags become PrepOptions and the sources of tools/prep/prep_pipeline.h, which does the work; this
// file prints the closing summary and chooses the exit code.
#include <malloc.h>

#include <cstdio>
#include <limits>
#include <string>

#include "core/io/folder_lock.h"
#include "core/parallel.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/memory.h"
#include "tools/prep/prep_pipeline.h"

namespace qloss {

static const char* kPrepUsage =
    "usage: qloss prep INPUT... --out DIR [--vertices V] [--min-vertices N] [--test-fraction F] [--seed S]\n"
    "                  [--metro-samples M] [--threads T] [--max-memory SIZE]\n"
    "       qloss prep --synthetic N --out DIR [same options]";

static const char* kPrepHelp =
    "Prepare a training dataset: the preprocessing of Agarwal et al. (BMVC 2019).\n\n%s\n\n"
    "  INPUT...            mesh files (.obj .ply .off .stl) and folders, searched recursively for them\n"
    "  --synthetic N       instead of files: N procedural CAD-like parts (default_part_recipes(N, seed),\n"
    "                      cycling through the 12 kinds), their recipes written to DIR/recipes.txt\n"
    "  --out DIR           the dataset folder to write (created if needed)\n"
    "  --vertices V        vertices per sample (default 2500, as the paper)\n"
    "  --min-vertices N    drop components with fewer vertices than this (default 100)\n"
    "  --test-fraction F   share of samples in the test split (default 0.1)\n"
    "  --seed S            seeds the split, the Hausdorff sampling and the synthetic parts (default 1)\n"
    "  --metro-samples M   surface samples per mesh for the Hausdorff error (default 2000)\n"
    "  --threads T         OpenMP threads (default: all cores); the files written do not depend on it\n"
    "  --max-memory SIZE   use at most this much memory (like 512M or 8G, decimal units), on top of the\n"
    "                      limits prep finds itself (see Memory below)\n\n"
    "Each file is read, cleaned (equal vertices welded, zero-area and duplicate faces removed) and split\n"
    "into connected components. A component with fewer than 4 vertices, (near) zero area, or fewer than\n"
    "--min-vertices vertices is dropped; every other one is refined and/or simplified (quadric edge\n"
    "collapse) to exactly V vertices, centred on its bounding box and scaled so its farthest vertex is at\n"
    "radius 1, and saved as DIR/samples/<file stem>_c<component>.safetensors (characters other than\n"
    "A-Z a-z 0-9 . _ - become _, as does a '.' after a '.'; files sharing a stem get _<hash of the path>\n"
    "added). Its metadata holds the source, the component, the input counts, and the Hausdorff distance\n"
    "between the sample and the original component, in units of the sample's radius.\n\n"
    "DIR gets samples/, train.txt and test.txt (sorted sample names), and manifest.tsv: one row per\n"
    "component (source, component, status kept / dropped:<reason> / failed:<reason>, input vertices and\n"
    "faces, output vertices, hausdorff, seconds, sample).\n\n"
    "Split: a sample is a test sample when splitmix64(FNV-1a(name) ^ splitmix64(seed)) / 2^64 < F, so it\n"
    "depends on the name only, never on what else is in the dataset. With 2 or more samples and F > 0\n"
    "at least one is a test sample; at least 2 stay in train when there are 3 or more.\n\n"
    "Resuming: a sample already in DIR that loads and has V vertices is not computed again (\"skipped\n"
    "(already prepared)\"), so running the same command again continues an interrupted prep.\n\n"
    "A bad file never stops the batch: its reason is in the summary and the manifest. Exit code 1 when no\n"
    "sample came out, or when a file named on the command line itself (not found in a folder) could not\n"
    "be read; 0 otherwise; 2 for a usage error. A sample that cannot be written (disk full, ...) stops the\n"
    "batch with exit code 1 naming the file; the samples written stay and a rerun continues. DIR is\n"
    "locked (DIR/.lock) while prep runs: a second prep into it refuses to start.\n\n"
    "Memory: before a file is read, the memory it needs is estimated from its size and its header (the\n"
    "triangle count; OBJ and ASCII STL lines are counted), for a mesh of about one vertex per two triangles:\n"
    "  %s.\n"
    "A file whose estimate is more than the memory available (the smallest of /proc/meminfo's\n"
    "MemAvailable, the room under the memory cgroup's limit, under RLIMIT_AS and RLIMIT_DATA, and\n"
    "--max-memory) is refused before it is read: it fails naming the estimate and the available memory,\n"
    "instead of the kernel killing prep. Files run in parallel only while their estimates fit together.\n"
    "Measured peak: 216-218 bytes per input triangle in every format (tools/prep/README.md).\n";

// --max-memory: a byte count with an optional decimal suffix k, M, G or T ("0": none given).
static int64_t memory_size(const std::string& text) {
  size_t used = 0;
  double x = -1.0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  const std::string suffix = text.substr(used);
  const double unit = suffix.empty() ? 1.0 : suffix == "k" ? 1e3 : suffix == "M" ? 1e6 : suffix == "G" ? 1e9 : suffix == "T" ? 1e12 : -1.0;
  if (!(x >= 0.0) || unit < 0.0 || !(x * unit < 9e18))
    throw UsageError("--max-memory must be like 512M or 8G, got '" + text + "'");
  return int64_t(x * unit);
}

static int prep_command(int argc, char** argv) {
  Args a(argc, argv, 2);
  if (a.help()) {
    std::printf(kPrepHelp, kPrepUsage, prep_memory_rates().c_str());
    return 0;
  }
  PrepOptions o;
  const std::string out = a.text("out", "");
  const int64_t synthetic = a.integer("synthetic", 0, 1, 1000000);
  o.vertices = int(a.integer("vertices", o.vertices, 4, 1 << 24));
  o.min_vertices = int(a.integer("min-vertices", o.min_vertices, 0, 1 << 30));
  o.test_fraction = a.real("test-fraction", o.test_fraction, 0.0, 1.0);
  o.seed = uint64_t(a.integer("seed", int64_t(o.seed), 0, std::numeric_limits<int64_t>::max()));
  o.metro_samples = a.integer("metro-samples", o.metro_samples, 1, 1 << 24);
  const int64_t threads = a.integer("threads", num_threads(), 1, 1024);
  const int64_t max_memory = memory_size(a.text("max-memory", "0"));
  a.finish();
  const std::vector<std::string> inputs = a.positional();
  if (out.empty()) throw UsageError("--out DIR is required (the dataset folder to write)");
  if (synthetic > 0 && !inputs.empty()) throw UsageError("give INPUT files or --synthetic N, not both");
  if (synthetic == 0 && inputs.empty())
    throw UsageError("nothing to prepare: give mesh files or folders, or --synthetic N");
  set_num_threads(int(threads));
  // main.cpp keeps freed memory for training's next step (no mmap, no trimming); prep's stages
  // allocate different things, and memory one stage freed (the file read, the simplifier's heap)
  // would stay resident under the next. So blocks of 1 MiB and more are mapped on their own and
  // given back when freed, and the heap's top is trimmed (tools/prep/README.md).
  mallopt(M_MMAP_MAX, 65536);  // glibc's default
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 20);
  o.memory_room = [max_memory] { return available_memory(max_memory); };
  const FolderLock lock(out, true);  // one prep per folder; an --out that cannot be written stops here

  std::vector<std::string> problems;
  const PrepResult result = synthetic > 0 ? prepare_synthetic(int(synthetic), out, o)
                                          : prepare_dataset(mesh_sources(inputs, problems), out, o);
  std::fputs(prep_summary(result, problems).c_str(), stderr);
  return prep_exit_code(result);
}

const Command kPrepCommand{"prep", kPrepUsage, "turn CAD meshes (or generated parts) into a training dataset",
                           prep_command};

}  // namespace qloss
