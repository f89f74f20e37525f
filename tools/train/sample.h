// sample.h: a prepared training sample and a prepared dataset folder.
//
// A sample is one connected mesh component, simplified to exactly N vertices (2500 by default) and
// normalised into the unit sphere (geometry/normalize_unit_sphere.h). It is stored as a safetensors
// file (core/io/safetensors.h: checksummed, written atomically) with
//   "vertices"  F32 (N, 3)   positions
//   "faces"     I64 (F, 3)   0-based triangles
// and metadata "format" = "qloss-sample-1", "source" (the input file), "component" (its index there),
// plus whatever the preparation recorded (counts, Hausdorff error of the simplification).
// A dataset folder DIR holds DIR/samples/<name>.safetensors, DIR/train.txt and DIR/test.txt (one
// sample name a line) and DIR/manifest.tsv (written by `qloss prep`).
#pragma once
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

struct Sample {
  std::string name;
  MatrixX3d V;  // #V by 3, as stored (float32 precision)
  MatrixX3i F;  // #F by 3
  std::map<std::string, std::string> metadata;
};

void save_sample(const std::string& path, const Sample& s);
Sample load_sample(const std::string& path);  // validates format, shapes and face indices
// The same from the file's bytes already in memory; `what` names them in errors.
Sample parse_sample(std::string_view bytes, const std::string& what);

// The sample names listed in DIR/<split>.txt ("train" or "test"), in file order. A name is a file
// name, never a path: a line that is not a sample_name_problem()-free name, or whose sample file
// resolves (through a symlink) outside DIR/samples/, is refused with the file and line number.
std::vector<std::string> read_split(const std::string& dir, const std::string& split);
std::string sample_path(const std::string& dir, const std::string& name);

// Why `name` cannot name a sample ("" when it can): it is empty, ".", "..", holds a '/', "..", a
// NUL or another control character. DIR/samples/<name>.safetensors must stay inside DIR/samples/.
std::string sample_name_problem(const std::string& name);

// Throws before any work when DIR cannot serve the split: UsageError when DIR/<split>.txt does not
// exist, Error naming the file and the system's reason when it cannot be read (no permission).
void check_dataset_readable(const std::string& dir, const std::string& split = "train");

// Every sample of a split, loaded and checked to have `vertices` vertices (0: any count, but all
// equal). Errors name the dataset, the sample and what differs; a count that differs is a
// UsageError (tools/cli.h: the data does not fit the command), a damaged file an Error.
std::vector<Sample> load_split(const std::string& dir, const std::string& split, int64_t vertices);

// Throws UsageError unless samples of `vertices` vertices (from `what`, named in the message) fit a
// model of kNN size k: each point's k neighbours (itself included) must be fewer than all points.
void check_vertices_for_k(const std::string& what, int64_t vertices, int64_t k);

}  // namespace qloss
