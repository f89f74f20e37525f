// prep_pipeline.h: meshes in, a training dataset folder out — the work of `qloss prep`.
//
// The preprocessing of Agarwal et al. (BMVC 2019): every input mesh is read
// (geometry/read_mesh.h), cleaned (clean_mesh.h) and split into connected components
// (connected_components.h). A component is dropped when it is degenerate (fewer than 4 vertices,
// or a total area that is zero relative to its size) or has fewer than min_vertices vertices;
// every other one is resampled to exactly `vertices` vertices (resample_to_count.h: refined,
// then simplified), normalised into the unit sphere (normalize_unit_sphere.h), and measured: the
// symmetric Hausdorff distance (metro.h) between the sample and the original component under
// the same normalisation, so it is in units of the sample's radius. Each kept component becomes
// DIR/samples/<stem>_c<component>.safetensors (tools/train/sample.h).
//
// Determinism: each source is processed on its own (the Metro samples come from an Rng seeded by
// the seed and the sample's name), so every file written is the same at any thread count.
// Sources run in parallel; the manifest and the split lists are written afterwards, in source
// order. A sample that exists already and loads with the right vertex count is kept as it is,
// so an interrupted run resumes where it stopped.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/parts/parts.h"
#include "tools/prep/prep_memory.h"
#include "tools/train/sample.h"

namespace qloss {

struct PrepOptions {
  int vertices = 2500;               // vertices per sample (the paper's 2500)
  int min_vertices = 100;            // smaller components are dropped
  double test_fraction = 0.1;        // see tools/prep/prep_split.h
  uint64_t seed = 1;                 // split, Metro samples, synthetic recipes
  int64_t metro_samples = 2000;      // uniform surface samples per mesh for the Hausdorff error
  bool progress = true;              // draw a progress bar on stderr
  // What may still be allocated (tools/memory.h's available_memory, as `qloss prep` passes it):
  // a source whose memory need (PrepSource::need) is more is refused before it is read, and
  // sources run in parallel only while their needs fit together (tools/prep/prep_memory.h).
  // Empty: no check.
  std::function<AvailableMemory()> memory_room;
};

// One mesh to prepare: a file, or a generated part.
struct PrepSource {
  std::string source;    // as recorded in the manifest and the samples' "source": a path or a recipe line
  std::string stem;      // sample names are <stem>_c<component>
  bool named = false;    // a file named on the command line itself (its failure fails the run)
  uint64_t cost = 0;     // an estimate of the work (bytes, vertices): big sources are started first
  std::function<void(MatrixX3d& V, MatrixX3i& F)> load;  // reads or generates it; throws qloss::Error
  std::function<MemoryNeed()> need;  // its estimated memory peak (prep_memory.h); empty: small (a generated part)
};

// One row of DIR/manifest.tsv: a component, or a whole source that yielded none.
struct PrepRow {
  std::string source;
  int component = -1;          // -1: the row is about the whole source (it failed, or had no faces)
  std::string name;            // the sample name ("" when the row is about the whole source)
  std::string status;          // "kept", "dropped:<reason>" or "failed:<reason>"
  bool skipped = false;        // kept: found already prepared in DIR, not computed again
  int64_t input_vertices = -1, input_faces = -1, output_vertices = -1;  // -1: not known
  double hausdorff = -1.0;     // -1: not measured
  double seconds = 0.0;        // time spent on it; a source's first row also holds the time to
                               // read, clean and split the source, so rows sum to the source's time
  std::string write_error;     // failed because its sample could not be written (disk full, ...)
};

struct PrepResult {
  std::string dir;                        // the dataset folder written
  int64_t sources = 0;
  std::vector<PrepRow> rows;              // in source order, each source's components in order
  std::vector<std::string> train, test;   // the split, sorted
  bool named_failed = false;              // a file named on the command line could not be read
  double seconds = 0.0;                   // wall time of the whole run
};

// The sources for `qloss prep INPUT...`: each input is a mesh file (any extension: read_mesh
// decides) or a folder searched recursively for .obj/.ply/.off/.stl (any case). All files are
// sorted by path and duplicates removed; stems that two files share get "_<8 hex digits of
// FNV-1a(path)>" appended. A path that does not exist is kept as a named file (it fails when
// read, with its reason in the manifest); a folder without meshes goes to `problems`. Each
// source's need is prep_memory_need of its file.
std::vector<PrepSource> mesh_sources(const std::vector<std::string>& inputs, std::vector<std::string>& problems);

// The sources for `qloss prep --synthetic N`: one per recipe (geometry/parts/parts.h), stem
// "<kind>_<seed>", source the recipe line.
std::vector<PrepSource> synthetic_sources(const std::vector<PartRecipe>& recipes);

// The steps of one source, for callers that want samples in memory (qloss reconstruct on a mesh
// file): mesh_components cleans a mesh as read (V #V by 3, F #F by 3) and splits it into its
// connected components, one mesh per component in component order (Vs, Fs); drop_reason says why
// a component makes no sample ("fewer-than-4-vertices", "zero-area", "under-<min_vertices>-
// vertices") or "" when it makes one; component_sample makes that sample as prepare_dataset
// writes it — resampled to o.vertices, normalised, its metadata filled (source, component, ...),
// the Hausdorff error in `hausdorff` — without writing it.
void mesh_components(const MatrixX3d& V, const MatrixX3i& F, std::vector<MatrixX3d>& Vs, std::vector<MatrixX3i>& Fs);
std::string drop_reason(const MatrixX3d& V, const MatrixX3i& F, int min_vertices);
Sample component_sample(const MatrixX3d& V, const MatrixX3i& F, const std::string& source, int component,
                        const std::string& name, const PrepOptions& o, double& hausdorff);

// Prepares every source into dir (created if needed) and writes dir/manifest.tsv, dir/train.txt
// and dir/test.txt. Never throws for a bad source: its problem is recorded in its row. Throws
// WriteError when dir cannot be written: a sample that cannot be written (disk full, EFBIG, EIO)
// stops the run (sources not yet started are not started), naming the file; the samples already
// written stay, so the same call once there is space again skips them and continues.
PrepResult prepare_dataset(const std::vector<PrepSource>& sources, const std::string& dir, const PrepOptions& options);

// `qloss prep --synthetic count`: default_part_recipes(count, options.seed), written one line
// each to dir/recipes.txt, then prepare_dataset(synthetic_sources(recipes), dir, options).
PrepResult prepare_synthetic(int count, const std::string& dir, const PrepOptions& options);

// The closing summary for stderr: sources read and failed, components kept (of which skipped as
// already prepared), dropped by reason, failures by name with their reason, the split, and the
// problems of mesh_sources.
std::string prep_summary(const PrepResult& result, const std::vector<std::string>& problems);

// One mesh (V #V by 3, F #F by 3, e.g. read_mesh's) prepared as a sample on the fly, as
// prepare_dataset would, without writing it: cleaned, split into components, the component of
// largest area among those not degenerate kept, resampled to exactly `vertices` vertices and
// normalised into the unit sphere. Throws qloss::Error naming `what` when no component is usable.
Sample prepare_mesh(const MatrixX3d& V, const MatrixX3i& F, int vertices, const std::string& what);

// Of mesh_components' components, the index of the one of largest area among those not degenerate
// (drop_reason with no vertex minimum); -1 when every one is. Ties keep the first.
int largest_component(const std::vector<MatrixX3d>& Vs, const std::vector<MatrixX3i>& Fs);

// 1 when nothing usable came out (no kept sample) or a file named on the command line could not
// be read; else 0.
int prep_exit_code(const PrepResult& result);

}  // namespace qloss
