// experiment.cpp: the rows of Table 1, training them in turn, the table and the figure (experiment.h).
#include "tools/experiment/experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "core/io/json.h"
#include "geometry/connected_components.h"
#include "core/io/file_bytes.h"
#include "tools/experiment/eval_record.h"
#include "tools/render/figure_grid.h"
#include "tools/train/evaluate.h"
#include "tools/render/png.h"
#include "tools/render/sharp_picture.h"
#include "tools/train/progress.h"
#include "tools/train/trained_model.h"
#include "tools/train/train_data.h"
#include "tools/train/trainer.h"

namespace qloss {

namespace fs = std::filesystem;

namespace {

std::string number_text(double x, const char* format = "%g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

int term_count(const LossWeights& w) {
  return int(w.chamfer != 0) + int(w.quadric != 0) + int(w.surface != 0) + int(w.normal != 0) + int(w.l1 != 0);
}

// Everything that decides the rows' results; a rerun into the same OUT must match it.
std::string settings_json(const ExperimentOptions& o) {
  Json j = Json::object();
  auto list = [](const std::vector<std::string>& v) {
    Json a = Json::array();
    for (const std::string& s : v) a.push_back(Json::string(s));
    return a;
  };
  j.set("experiment", Json::string("table1"));
  j.set("data", list(o.data));
  j.set("tests", list(o.tests));
  j.set("preset", Json::string(o.preset));
  j.set("points", Json::integer(o.points));
  j.set("normals", Json::string(o.normals));
  j.set("sharp_angle", Json::number(o.sharp_angle));
  j.set("batch", Json::integer(o.batch));
  j.set("seed", Json::integer(o.seed));
  j.set("lr", Json::number(o.lr));
  j.set("lr_quadric", Json::number(o.lr_quadric));
  return to_json(j, 2) + "\n";
}

TrainConfig base_config(const ExperimentOptions& o) {
  TrainConfig c;
  c.data = o.data[0];
  c.more_data.assign(o.data.begin() + 1, o.data.end());
  c.model = model_preset(o.preset);
  if (o.points > 0) c.model.points = o.points;
  c.epochs = o.epochs;
  c.batch = o.batch;
  c.seed = o.seed;
  c.threads = o.threads;
  c.normals = o.normals == "area" ? NormalWeighting::Area : NormalWeighting::Uniform;
  return c;
}

// Epochs already in a row's metrics.csv (for the ETA only; --resume decides what is really done).
int64_t epochs_logged(const fs::path& run) {
  std::ifstream in(run / "metrics.csv");
  int64_t lines = 0;
  std::string line;
  while (std::getline(in, line)) lines += !line.empty();
  return std::max<int64_t>(0, lines - 1);
}

// Sum of timing.csv's seconds column: the row's training time, over all its sessions.
double training_seconds(const fs::path& run) {
  std::ifstream in(run / "timing.csv");
  std::string line;
  double total = 0;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const size_t a = line.find(',');
    if (a != std::string::npos) total += std::strtod(line.c_str() + a + 1, nullptr);
  }
  return total;
}

// Trains one row (or continues it). The other weight of a two-term row comes from initial_loss_terms.
int train_row(const ExperimentRow& row, const ExperimentOptions& o, const fs::path& run,
              const std::function<void(int64_t, double)>& on_epoch) {
  TrainConfig c;
  const bool resume = fs::exists(run / "last.safetensors");
  if (resume) {
    c = load_config((run / "config.json").string());
  } else {
    c = base_config(o);
    c.weights = row.weights;
    c.lr = row.lr;
    if (term_count(row.weights) == 2) {
      const auto terms = initial_loss_terms(c);  // both weights 1 here
      QLOSS_CHECK(terms.size() == 2 && terms[0].first == "chamfer", "calibration of ", row.id, ": expected chamfer and one more term");
      const double ratio = terms[0].second / terms[1].second;
      QLOSS_CHECK(std::isfinite(ratio) && ratio > 0, "calibration of ", row.id, ": mean ", terms[1].first, " is ",
                  terms[1].second, " at initialisation, cannot weight it against chamfer ", terms[0].second);
      LossWeights w = row.weights;
      if (w.quadric != 0) w.quadric = ratio;
      if (w.surface != 0) w.surface = ratio;
      if (w.normal != 0) w.normal = ratio;
      if (w.l1 != 0) w.l1 = ratio;
      c.weights = parse_loss_weights(format_loss_weights(w));  // exactly what config.json will give back
      c.calibration = "chamfer weight 1, " + terms[1].first + " weight = mean chamfer / mean " + terms[1].first +
                      " over the train split with the initialised model before any update = " +
                      number_text(terms[0].second, "%.6g") + " / " + number_text(terms[1].second, "%.6g");
    }
    fs::create_directories(run);
  }
  c.out = run.string();
  c.epochs = o.epochs;
  c.threads = o.threads;
  c.stop_after_steps = o.stop_after_steps;
  c.on_epoch = on_epoch;
  return run_training(c, resume);
}

struct RowResult {
  const ExperimentRow* row;
  std::string weights, calibration;
  double seconds = 0;
  int64_t epochs = 0;
  std::vector<std::vector<ShapeMetrics>> blocks;  // per test block, per shape
  std::vector<Reconstruction> figure;             // the figure's shapes (of the first block)
};

std::vector<double> column(const std::vector<ShapeMetrics>& rows, double ShapeMetrics::*f) {
  std::vector<double> v;
  for (const ShapeMetrics& m : rows) v.push_back(m.*f);
  return v;
}

// The summary columns of one row on one block: (name, value) in table order.
std::vector<std::pair<std::string, double>> summary(const std::vector<ShapeMetrics>& m) {
  return {{"cd_x1e3_median", median_defined(column(m, &ShapeMetrics::chamfer_x1e3))},
          {"cd_x1e3_max", max_defined(column(m, &ShapeMetrics::chamfer_x1e3))},
          {"metro_x10_median", median_defined(column(m, &ShapeMetrics::metro_x10))},
          {"metro_x10_max", max_defined(column(m, &ShapeMetrics::metro_x10))},
          {"fscore_1pct_median", median_defined(column(m, &ShapeMetrics::fscore))},
          {"edge_recall_1pct_median", median_defined(column(m, &ShapeMetrics::edge_recall_1pct))},
          {"edge_recall_2pct_median", median_defined(column(m, &ShapeMetrics::edge_recall_2pct))},
          {"edge_distance_mean_median", median_defined(column(m, &ShapeMetrics::edge_distance_mean))},
          {"edge_distance_max_max", max_defined(column(m, &ShapeMetrics::edge_distance_max))},
          {"corner_recall_1pct_median", median_defined(column(m, &ShapeMetrics::corner_recall_1pct))}};
}

std::string table_cell(double x) { return std::isnan(x) ? "—" : number_text(x, "%.3g"); }

// The figure's shapes: 4 spread over the block (all when fewer).
std::vector<size_t> figure_shapes(size_t n) {
  std::vector<size_t> picks;
  const size_t k = std::min<size_t>(4, n);
  for (size_t i = 0; i < k; ++i) picks.push_back(i * n / k);
  return picks;
}

// A reconstruction's AtlasNet patch meshes, each patch (connected component) in its patch_colour.
GridRow patch_meshes(const Reconstruction& r) {
  Eigen::VectorXi component;
  connected_components(r.patch_F, component);
  GridRow g{"", r.patch_V, r.patch_F, {}, {}};
  for (Eigen::Index f = 0; f < component.size(); ++f) g.colours.push_back(patch_colour(component[f]));
  return g;
}

std::string caption_number(double x) { return std::isnan(x) ? "n/a" : number_text(x, "%.3g"); }

// table1.png: the input row, then a row per table row; a column per figure shape (shapes[picks[k]]):
// the row's patch meshes, captioned with its Chamfer x10^3 and Metro x10 on that shape.
// table1_sharp.png: a row per table row, the same columns: the input mesh with its sharp-edge
// samples, green where the row's reconstruction comes within 1 % of the diagonal, red where not.
void write_figures(const fs::path& out, const std::vector<Sample>& shapes, const std::vector<size_t>& picks,
                   const std::vector<RowResult>& results, double sharp_angle) {
  constexpr Rgb kInput{176, 196, 222}, kBackdrop{222, 226, 232}, kText{20, 20, 20};
  FigureGrid figure{.row_labels = {"input"}, .column_labels = {}, .cells = {}, .view = standard_views()[0],
                    .legend = {{"CD x10^3", kText}, {"Metro x10", kText}}};
  for (size_t s : picks) {
    figure.column_labels.push_back(shapes[s].name);
    figure.cells.push_back({{{"", shapes[s].V, shapes[s].F, kInput, {}}}, std::to_string(shapes[s].F.rows()) + " faces"});
  }
  FigureGrid sharp{.row_labels = {}, .column_labels = figure.column_labels, .cells = {}, .view = figure.view,
                   .legend = {{"within 1%", kRecalled}, {"missed", kMissed}}};
  for (const RowResult& r : results) {
    figure.row_labels.push_back(r.row->label);
    sharp.row_labels.push_back(r.row->label);
    for (size_t k = 0; k < picks.size(); ++k) {
      const ShapeMetrics& m = r.blocks[0][picks[k]];
      figure.cells.push_back(
          {{patch_meshes(r.figure[k])}, "CD " + caption_number(m.chamfer_x1e3) + "  Metro " + caption_number(m.metro_x10)});
      const Sample& s = shapes[picks[k]];
      Eigen::Index recalled = 0, samples = 0;
      GridRow edges = sharp_recall_samples({.V = s.V, .F = s.F, .recon = r.figure[k].points, .angle_deg = sharp_angle},
                                           &recalled, &samples);
      const std::string caption =
          samples == 0 ? "no sharp edges"
                       : number_text(100.0 * double(recalled) / double(samples), "%.0f") + "% of " +
                             std::to_string(samples) + " edge samples";
      sharp.cells.push_back({{{"", s.V, s.F, kBackdrop, {}}, std::move(edges)}, caption});
    }
  }
  write_png((out / "table1.png").string(), render_figure_grid(figure));
  write_png((out / "table1_sharp.png").string(), render_figure_grid(sharp));
}

}  // namespace

std::vector<ExperimentRow> table1_rows(double lr, double lr_quadric) {
  auto w = [](double chamfer, double quadric, double surface, double normal) {
    return LossWeights{chamfer, quadric, surface, normal, 0.0};
  };
  std::vector<ExperimentRow> rows = {
      {"normal", "Normal", w(0, 0, 0, 1), lr},
      {"surface", "Surface", w(0, 0, 1, 0), lr},
      {"quadric", "Quadric", w(0, 1, 0, 0), lr_quadric},
      {"chamfer", "Chamfer", w(1, 0, 0, 0), lr},
      {"normal_chamfer", "Normal + Chamfer", w(1, 0, 0, 1), lr},
      {"surface_chamfer", "Surface + Chamfer", w(1, 0, 1, 0), lr},
      {"quadric_chamfer", "Quadric + Chamfer", w(1, 1, 0, 0), lr_quadric},
  };
  if (lr_quadric != lr) {
    const std::string at = number_text(lr);
    rows.push_back({"quadric-lr" + at, "Quadric (lr " + at + ")", w(0, 1, 0, 0), lr});
    rows.push_back({"quadric_chamfer-lr" + at, "Quadric + Chamfer (lr " + at + ")", w(1, 1, 0, 0), lr});
  }
  return rows;
}

std::vector<ExperimentRow> select_rows(const ExperimentOptions& o) {
  const std::vector<ExperimentRow> all = table1_rows(o.lr, o.lr_quadric);
  if (o.rows.empty()) return all;
  std::vector<ExperimentRow> rows;
  for (const std::string& id : o.rows) {
    auto it = std::find_if(all.begin(), all.end(), [&](const ExperimentRow& r) { return r.id == id; });
    if (it == all.end()) {
      std::string names;
      for (const ExperimentRow& r : all) names += (names.empty() ? "" : ", ") + r.id;
      throw UsageError("--rows: unknown row '" + id + "' (rows: " + names + ")");
    }
    if (std::any_of(rows.begin(), rows.end(), [&](const ExperimentRow& r) { return r.id == id; }))
      throw UsageError("--rows: '" + id + "' given twice");
    rows.push_back(*it);
  }
  return rows;
}

int run_table1(const ExperimentOptions& o) {
  QLOSS_CHECK(!o.data.empty(), "experiment: no data folder");
  const fs::path out(o.out);
  fs::create_directories(out / "rows");
  const std::string settings = settings_json(o);
  const fs::path settings_path = out / "experiment.json";
  if (fs::exists(settings_path)) {
    if (read_file_bytes(settings_path.string()) != settings)
      throw UsageError(o.out + " holds an experiment with other settings (" + settings_path.string() +
                       "); only --epochs, --rows and --threads may change between runs into one folder");
  } else {
    write_file_atomically(settings_path.string(), settings);
  }

  const std::vector<ExperimentRow> chosen = select_rows(o);
  std::vector<const ExperimentRow*> rows;
  for (const ExperimentRow& r : chosen) rows.push_back(&r);

  // Training, row by row, with a progress line per epoch: row, epoch, ETA of the row and of all.
  std::vector<int64_t> done(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) done[i] = std::min(o.epochs, epochs_logged(out / "rows" / rows[i]->id));
  double timed_seconds = 0;
  int64_t timed_epochs = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const ExperimentRow& row = *rows[i];
    auto on_epoch = [&, i](int64_t epoch, double seconds) {
      timed_seconds += seconds;
      ++timed_epochs;
      done[i] = epoch;
      int64_t left = 0;
      for (size_t j = 0; j < rows.size(); ++j) left += o.epochs - done[j];
      const double per_epoch = timed_seconds / double(timed_epochs);
      std::fprintf(stderr, "table1: row %zu/%zu %s: epoch %lld/%lld (%.1fs), row ETA %s, all rows ETA %s\n", i + 1,
                   rows.size(), row.id.c_str(), (long long)epoch, (long long)o.epochs, seconds,
                   format_duration(per_epoch * double(o.epochs - epoch)).c_str(),
                   format_duration(per_epoch * double(left)).c_str());
    };
    std::fprintf(stderr, "table1: row %zu/%zu %s (%s, lr %g)\n", i + 1, rows.size(), row.id.c_str(), row.label.c_str(), row.lr);
    const int rc = train_row(row, o, out / "rows" / row.id, on_epoch);
    if (rc != 0) {
      std::fprintf(stderr, "table1: interrupted in row %s; run the same command again to continue\n", row.id.c_str());
      return rc;
    }
  }

  // Evaluation of every row's final model (last.safetensors) on every block.
  std::vector<std::string> tests = o.tests.empty() ? o.data : o.tests;
  std::vector<std::string> block_names;
  std::vector<std::vector<Sample>> blocks;
  for (const std::string& dir : tests) {
    std::string name = fs::path(dir).lexically_normal().filename().string();
    if (name.empty() || name == "." || name == "..") name = "test";
    while (std::find(block_names.begin(), block_names.end(), name) != block_names.end()) name += "_";
    block_names.push_back(name);
    if (!fs::exists(fs::path(dir) / "test.txt"))
      throw UsageError(dir + ": no test.txt (is it a dataset folder made by qloss prep?)");
    blocks.push_back(load_split(dir, "test", 0));
    if (blocks.back().empty()) throw UsageError(dir + ": the test split lists no samples");
  }
  const std::vector<size_t> picks = figure_shapes(blocks[0].size());
  std::vector<RowResult> results;
  for (const ExperimentRow* row : rows) {
    const fs::path run = out / "rows" / row->id;
    const std::string checkpoint = (run / "last.safetensors").string();
    TrainedModel t = load_trained(checkpoint);
    RowResult r{row, format_loss_weights(t.config.weights), t.config.calibration, training_seconds(run),
                epochs_logged(run), {}, {}};
    for (size_t b = 0; b < blocks.size(); ++b) {
      check_vertices_for_k(tests[b], blocks[b][0].V.rows(), t.config.model.k);
      const fs::path dir = run / ("eval_" + block_names[b]);
      const EvalOptions eval{0, o.sharp_angle};
      const Json inputs = evaluation_inputs(checkpoint, tests[b], blocks[b], eval.sharp_angle_deg, eval.sharp_spacing,
                                            t.config.model.points);
      if (evaluation_is_current(dir.string(), inputs)) {
        std::fprintf(stderr, "table1: %s on %s: reused %s (%s; checkpoint, test shapes and settings unchanged)\n",
                     row->id.c_str(), block_names[b].c_str(), dir.c_str(), checkpoint_position(inputs).c_str());
        if (b == 0)
          for (size_t s : picks) r.figure.push_back(reconstruct(*t.model, blocks[0][s].V));
      } else {
        std::vector<ShapeMetrics> metrics;
        Progress bar(int64_t(blocks[b].size()), "shapes");
        for (size_t s = 0; s < blocks[b].size(); ++s) {
          const Reconstruction rec = reconstruct(*t.model, blocks[b][s].V);
          metrics.push_back(evaluate_shape(blocks[b][s], rec, EvalOptions{uint64_t(s), o.sharp_angle}));
          if (b == 0 && std::find(picks.begin(), picks.end(), s) != picks.end()) r.figure.push_back(rec);
          bar.update(int64_t(s + 1), row->id + " on " + block_names[b], std::max<int64_t>(1, int64_t(blocks[b].size()) / 4));
        }
        bar.finish("evaluated " + row->id + " on " + block_names[b] + " (" + checkpoint_position(inputs) + ")");
        write_evaluation(metrics, dir.string(), "qloss experiment table1: " + row->label + " on " + tests[b] + " (test)", eval);
        write_evaluation_record(dir.string(), inputs);
      }
      // The table is eval.csv's, as written, whether evaluated now or before: a rerun gives its bytes.
      const std::string csv = (dir / "eval.csv").string();
      r.blocks.push_back(parse_evaluation(read_file_bytes(csv), csv));
    }
    results.push_back(std::move(r));
  }

  // table1.csv: one line per (block, row); table1.md: one table per block.
  std::string csv = "block,row,label,lr,loss,epochs,train_seconds";
  for (const auto& [name, value] : summary(results[0].blocks[0])) csv += "," + name;
  csv += "\n";
  std::ostringstream md;
  md << "# Table 1, regenerated by qloss\n\n"
     << "Command: `" << o.command << "`\n\n"
     << "Preset " << o.preset << ", " << o.epochs << " epochs, batch " << o.batch << ", seed " << o.seed
     << ", Adam, lr x 0.8 every 100 epochs. Training data: ";
  for (size_t i = 0; i < o.data.size(); ++i) md << (i ? ", " : "") << "`" << o.data[i] << "` (train split)";
  md << ". Every row is evaluated with its final model (last.safetensors). Two-term rows: weights set so both "
        "terms are equal at initialisation (see each row's config.json, \"calibration\").\n";
  for (size_t b = 0; b < blocks.size(); ++b) {
    md << "\n## Test block `" << block_names[b] << "`: " << blocks[b].size() << " test shapes of `" << tests[b] << "`\n\n"
       << "| network | lr | CD x10^3 median | CD x10^3 max | Metro x10 median | Metro x10 max | F-score 1% median | "
          "edge recall 1% | edge recall 2% | edge dist. mean | edge dist. max | corner recall 1% | train time |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const RowResult& r : results) {
      const auto s = summary(r.blocks[b]);
      md << "| " << r.row->label << " | " << number_text(r.row->lr) << " |";
      csv += block_names[b] + "," + r.row->id + "," + r.row->label + "," + number_text(r.row->lr) + ",\"" + r.weights +
             "\"," + std::to_string(r.epochs) + "," + number_text(r.seconds, "%.1f");
      for (const auto& [name, value] : s) {
        md << " " << table_cell(value) << " |";
        csv.append(",").append(number_text(value, "%.6g"));  // not "," + ...: GCC 12's -Wrestrict false alarm
      }
      md << " " << format_duration(r.seconds) << " |\n";
      csv += "\n";
    }
  }
  md << "\nSharp features (geometry/sharp_edges.h): edges of the input mesh with a dihedral angle of at least "
     << number_text(o.sharp_angle) << " degrees (and boundary edges), sampled every 0.5 % of the bounding-box diagonal; "
        "corners: vertices where 3 or more meet. Edge / corner recall at 1 % and 2 %: the share of samples / corners with a "
        "reconstructed point within 1 % / 2 % of the diagonal (median over the shapes that have them). Edge distance: "
        "from each sample to its nearest reconstructed point, mean per shape (median over shapes) and max (max over shapes), "
        "in units of the unit sphere. Per shape: rows/<id>/eval_<block>/eval.csv.\n";
  md << "\n## Loss weights\n\n| network | loss | calibration |\n|---|---|---|\n";
  for (const RowResult& r : results)
    md << "| " << r.row->label << " | `" << r.weights << "` | " << (r.calibration.empty() ? "—" : r.calibration) << " |\n";
  write_file_atomically((out / "table1.csv").string(), csv);
  write_file_atomically((out / "table1.md").string(), md.str());

  write_figures(out, blocks[0], picks, results, o.sharp_angle);
  std::printf("%s\n%s\n%s\n%s\n", (out / "table1.md").c_str(), (out / "table1.csv").c_str(), (out / "table1.png").c_str(),
              (out / "table1_sharp.png").c_str());
  return 0;
}

}  // namespace qloss
