// prep_pipeline.cpp: one source to samples, all sources in parallel, then the manifest and the
// split (see prep_pipeline.h).
#include "tools/prep/prep_pipeline.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <set>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/rng.h"
#include "geometry/clean_mesh.h"
#include "geometry/connected_components.h"
#include "geometry/metro.h"
#include "geometry/normalize_unit_sphere.h"
#include "geometry/resample_to_count.h"
#include "tools/prep/prep_split.h"
#include "tools/train/progress.h"
#include "tools/train/sample.h"

namespace qloss {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

static std::string number(double x, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// A message as one manifest field: no tabs or line breaks.
static std::string one_field(std::string text) {
  for (char& c : text)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return text;
}

static double surface_area(const MatrixX3d& V, const MatrixX3i& F) {
  double area = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    area += 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
  return area;
}

// Cleaning has removed faces of exactly zero area, so "zero-area" is relative: a component whose
// triangles are all slivers, with total area below 1e-12 of its bounding box diagonal squared.
std::string drop_reason(const MatrixX3d& V, const MatrixX3i& F, int min_vertices) {
  if (V.rows() < 4) return "fewer-than-4-vertices";
  const double area = surface_area(V, F);
  const double diagonal2 = (V.colwise().maxCoeff() - V.colwise().minCoeff()).squaredNorm();
  if (!(area > 1e-12 * diagonal2)) return "zero-area";
  if (V.rows() < min_vertices) return "under-" + std::to_string(min_vertices) + "-vertices";
  return "";
}

// True when path holds a sample that loads and has the wanted vertex count; fills the row's
// output figures from it. Anything else (absent, damaged, another count) means: make it again.
static bool already_prepared(const std::string& path, int vertices, PrepRow& row) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  try {
    const Sample s = load_sample(path);
    if (s.V.rows() != vertices) return false;
    const auto h = s.metadata.find("hausdorff");
    row.hausdorff = h == s.metadata.end() ? -1.0 : std::stod(h->second);
    row.output_vertices = s.V.rows();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

Sample component_sample(const MatrixX3d& V, const MatrixX3i& F, const std::string& source, int component,
                        const std::string& name, const PrepOptions& o, double& hausdorff) {
  Sample s;
  s.name = name;
  MatrixX3d R;
  resample_to_count(V, F, o.vertices, R, s.F);
  const UnitSphere t = normalize_unit_sphere(R, s.V);
  // The original under the sample's own normalisation, so the error is in units of its radius.
  const MatrixX3d U = (V.rowwise() - t.centre) / t.scale;
  Rng rng(o.seed, fnv1a64(name));
  hausdorff = metro(U, F, s.V, s.F, o.metro_samples, rng).hausdorff;
  s.metadata = {{"source", source},
                {"component", std::to_string(component)},
                {"input_vertices", std::to_string(V.rows())},
                {"input_faces", std::to_string(F.rows())},
                {"hausdorff", number(hausdorff, 9)},
                {"hausdorff_samples", std::to_string(o.metro_samples)},
                {"unit_sphere_centre", number(t.centre(0), 17) + " " + number(t.centre(1), 17) + " " +
                                           number(t.centre(2), 17)},
                {"unit_sphere_scale", number(t.scale, 17)}};
  return s;
}

void mesh_components(const MatrixX3d& V, const MatrixX3i& F, std::vector<MatrixX3d>& Vs, std::vector<MatrixX3i>& Fs) {
  MatrixX3d CV;
  MatrixX3i CF;
  clean_mesh(V, F, CV, CF);
  Eigen::VectorXi C;
  connected_components(CF, C);
  component_meshes(CV, CF, C, Vs, Fs);
}

static PrepRow prepare_component(const PrepSource& src, int c, const MatrixX3d& V, const MatrixX3i& F,
                                 const std::string& dir, const PrepOptions& o) {
  const Clock::time_point t0 = Clock::now();
  PrepRow row;
  row.source = src.source;
  row.component = c;
  row.name = src.stem + "_c" + std::to_string(c);
  row.input_vertices = V.rows();
  row.input_faces = F.rows();
  const std::string reason = drop_reason(V, F, o.min_vertices), path = sample_path(dir, row.name);
  if (!reason.empty()) {
    row.status = "dropped:" + reason;
  } else if (already_prepared(path, o.vertices, row)) {
    row.status = "kept";
    row.skipped = true;
  } else {
    try {
      const Sample s = component_sample(V, F, src.source, c, row.name, o, row.hausdorff);
      row.output_vertices = s.V.rows();
      save_sample(path, s);
      row.status = "kept";
    } catch (const WriteError& e) {  // the disk's fault, not the mesh's: prepare_dataset stops
      row.status = "failed:" + one_field(e.what());
      row.write_error = e.what();
    } catch (const std::exception& e) {
      row.status = "failed:" + one_field(e.what());
    }
  }
  row.seconds = seconds_since(t0);
  return row;
}

// The memory of a source stays counted in the gate until its last component is done (RAII).
struct GatePass {
  MemoryGate* gate = nullptr;
  MemoryNeed need;
  ~GatePass() {
    if (gate) gate->leave(need);
  }
};

// Every row of one source. Never throws: it runs inside the parallel loop, where an exception
// cannot leave (core/error.h), so each failure becomes its row's status.
static std::vector<PrepRow> prepare_source(const PrepSource& src, const std::string& dir, const PrepOptions& o,
                                           MemoryGate* gate) {
  const Clock::time_point t0 = Clock::now();
  PrepRow whole;
  whole.source = src.source;
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  GatePass pass;
  try {
    if (gate && src.need) {
      pass.need = src.need();
      gate->enter(pass.need, src.source);
      pass.gate = gate;
    }
    MatrixX3d V;
    MatrixX3i F;
    src.load(V, F);
    whole.input_vertices = V.rows();
    whole.input_faces = F.rows();
    mesh_components(V, F, Vs, Fs);
    if (Vs.empty()) whole.status = "dropped:no-faces";
  } catch (const std::exception& e) {
    whole.status = "failed:" + one_field(e.what());
  }
  whole.seconds = seconds_since(t0);
  if (!whole.status.empty()) return {whole};
  std::vector<PrepRow> rows;
  for (size_t c = 0; c < Vs.size(); ++c) rows.push_back(prepare_component(src, int(c), Vs[c], Fs[c], dir, o));
  rows.front().seconds += whole.seconds;
  return rows;
}

static std::string manifest_text(const std::vector<PrepRow>& rows) {
  auto count = [](int64_t n) { return n < 0 ? std::string("-") : std::to_string(n); };
  std::string text =
      "source\tcomponent\tstatus\tinput_vertices\tinput_faces\toutput_vertices\thausdorff\tseconds\tsample\n";
  for (const PrepRow& r : rows) {
    text += one_field(r.source) + "\t" + count(r.component) + "\t" + r.status + "\t" + count(r.input_vertices) + "\t" +
            count(r.input_faces) + "\t" + count(r.output_vertices) + "\t" +
            (r.hausdorff < 0.0 ? "-" : number(r.hausdorff, 6)) + "\t" + number(r.seconds, 3) + "\t" +
            (r.status == "kept" ? r.name : "-") + "\n";
  }
  return text;
}

static std::string lines(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += n + "\n";
  return text;
}

PrepResult prepare_dataset(const std::vector<PrepSource>& sources, const std::string& dir, const PrepOptions& o) {
  const Clock::time_point t0 = Clock::now();
  std::set<std::string> stems;
  for (const PrepSource& s : sources)
    QLOSS_CHECK(stems.insert(s.stem).second, "prepare_dataset: two sources share the stem '", s.stem, "'");
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "samples", ec);
  if (ec) throw WriteError(dir + ": cannot create the dataset folder: " + ec.message());

  const int64_t n = int64_t(sources.size());
  std::vector<size_t> order(sources.size());  // biggest first, so no big source starts last
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return sources[a].cost > sources[b].cost; });
  std::vector<std::vector<PrepRow>> per_source(sources.size());
  Progress progress(n, "meshes");
  int64_t done = 0, kept = 0, dropped = 0, failed = 0;
  auto detail = [&] {
    return std::to_string(kept) + " kept, " + std::to_string(dropped) + " dropped, " + std::to_string(failed) +
           " failed";
  };
  // Not parallel_for (core/parallel.h): its static chunks would give the first thread all the big
  // sources. Dynamic scheduling only changes which thread computes a source, never what: each
  // iteration writes only per_source[s] and its own sample files, so every output is the same at
  // any thread count.
  std::atomic<bool> write_failed{false};  // a sample could not be written: start no more sources
  std::unique_ptr<MemoryGate> gate;
  if (o.memory_room) gate = std::make_unique<MemoryGate>(o.memory_room);
#pragma omp parallel for schedule(dynamic, 1) if (n > 1)
  for (int64_t i = 0; i < n; ++i) {
    if (write_failed) continue;
    const size_t s = order[size_t(i)];
    per_source[s] = prepare_source(sources[s], dir, o, gate.get());
#pragma omp critical(qloss_prep_progress)
    {
      for (const PrepRow& r : per_source[s]) {
        kept += r.status == "kept";
        dropped += r.status.rfind("dropped:", 0) == 0;
        failed += r.status.rfind("failed:", 0) == 0;
        if (!r.write_error.empty()) write_failed = true;
      }
      ++done;
      // The last line is finish()'s.
      if (o.progress && done < n) progress.update(done, detail(), std::max<int64_t>(1, n / 50));
    }
  }
  if (o.progress) progress.finish(detail() + (write_failed ? "; stopped: a sample could not be written" : ""));
  for (const std::vector<PrepRow>& rows : per_source)  // the first in source order, at any thread count
    for (const PrepRow& r : rows)
      if (!r.write_error.empty())
        throw WriteError(r.write_error + " (" + std::to_string(kept) +
                         " samples are written and kept: run the same command again once it can write)");

  PrepResult result;
  result.dir = dir;
  result.sources = n;
  std::vector<std::string> names;
  for (size_t s = 0; s < sources.size(); ++s) {
    for (const PrepRow& r : per_source[s]) {
      if (r.status == "kept") names.push_back(r.name);
      if (r.component < 0 && r.status.rfind("failed:", 0) == 0 && sources[s].named) result.named_failed = true;
      result.rows.push_back(r);
    }
  }
  split_train_test(names, o.test_fraction, o.seed, result.train, result.test);
  write_file_atomically((fs::path(dir) / "manifest.tsv").string(), manifest_text(result.rows));
  write_file_atomically((fs::path(dir) / "train.txt").string(), lines(result.train));
  write_file_atomically((fs::path(dir) / "test.txt").string(), lines(result.test));
  result.seconds = seconds_since(t0);
  return result;
}

PrepResult prepare_synthetic(int count, const std::string& dir, const PrepOptions& o) {
  const std::vector<PartRecipe> recipes = default_part_recipes(count, o.seed);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw WriteError(dir + ": cannot create the dataset folder: " + ec.message());
  std::string text;
  for (const PartRecipe& r : recipes) text += part_recipe_line(r) + "\n";
  write_file_atomically((fs::path(dir) / "recipes.txt").string(), text);
  return prepare_dataset(synthetic_sources(recipes), dir, o);
}

int largest_component(const std::vector<MatrixX3d>& Vs, const std::vector<MatrixX3i>& Fs) {
  int best = -1;
  double best_area = 0.0;
  for (size_t c = 0; c < Vs.size(); ++c) {
    if (!drop_reason(Vs[c], Fs[c], 4).empty()) continue;
    const double area = surface_area(Vs[c], Fs[c]);
    if (area > best_area) best = int(c), best_area = area;  // ties keep the first
  }
  return best;
}

Sample prepare_mesh(const MatrixX3d& V, const MatrixX3i& F, int vertices, const std::string& what) {
  std::vector<MatrixX3d> Vs;
  std::vector<MatrixX3i> Fs;
  mesh_components(V, F, Vs, Fs);
  const int best = largest_component(Vs, Fs);
  QLOSS_CHECK(best >= 0, what, ": no usable component (", Vs.size(), " components, all degenerate or empty)");
  Sample s;
  s.name = fs::path(what).stem().string();
  MatrixX3d R;
  resample_to_count(Vs[size_t(best)], Fs[size_t(best)], vertices, R, s.F);
  normalize_unit_sphere(R, s.V);
  s.metadata = {{"source", what}, {"component", std::to_string(best)}};
  return s;
}

}  // namespace qloss
