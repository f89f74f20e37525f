// evaluate.cpp: per-shape metrics and the summary files.
#include "tools/train/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "geometry/metro.h"
#include "geometry/normals.h"
#include "geometry/point_metrics.h"
#include "geometry/quadrics.h"
#include "geometry/sample_surface.h"
#include "geometry/sharp_metrics.h"
#include "losses/chamfer.h"
#include "losses/quadric.h"

namespace qloss {

static Tensor as_tensor(const MatrixX3d& P) {
  std::vector<float> v(size_t(P.size()));
  for (Eigen::Index i = 0; i < P.size(); ++i) v[size_t(i)] = float(P.data()[i]);
  return Tensor::from({1, P.rows(), 3}, std::move(v));
}

// The fraction of the points Q within tau of some point of P; NaN without Q, 0 without P.
static double share_near(const MatrixX3d& Q, const MatrixX3d& P, double tau) {
  if (P.rows() == 0) return Q.rows() == 0 ? std::nan("") : 0.0;
  return fraction_below(nearest_distances(P, Q), tau);
}

// The annotation fields of m: the annotated sharp curves against the points and the detector.
static void add_annotated_metrics(const SharpCurves& a, const Reconstruction& r, const SharpSamples& detected,
                                  double spacing, double diagonal, ShapeMetrics& m) {
  const SharpSamples annotated = edge_samples(a.V, a.E, spacing);
  const SharpMetrics q = sharp_metrics(r.points, annotated, diagonal);
  m.annotated = true;
  m.annotated_segments = a.E.rows();
  m.annotated_recall_1pct = q.edge_recall_1pct;
  m.annotated_recall_2pct = q.edge_recall_2pct;
  m.annotated_distance_mean = q.edge_distance_mean;
  m.annotated_near_detector_1pct = share_near(annotated.points, detected.points, 0.01 * diagonal);
  m.detector_near_annotated_1pct = share_near(detected.points, annotated.points, 0.01 * diagonal);
}

// The sharp-feature fields of m: the input's sharp edges and corners against the points, and the
// annotation's when there is one.
static void add_sharp_metrics(const Sample& s, const Reconstruction& r, const EvalOptions& options,
                              const SharpCurves* annotated, ShapeMetrics& m) {
  const SharpEdges sharp = sharp_edges(s.V, s.F, {.angle_deg = options.sharp_angle_deg});
  const double diagonal = bounding_box_diagonal(s.V);
  m.sharp_edges = sharp.E.rows();
  m.corners = sharp.corners.size();
  const SharpSamples detected = sharp_edge_samples(s.V, sharp, options.sharp_spacing * diagonal);
  if (annotated) add_annotated_metrics(*annotated, r, detected, options.sharp_spacing * diagonal, diagonal, m);
  const SharpMetrics q = sharp_metrics(r.points, detected, diagonal);
  m.edge_recall_1pct = q.edge_recall_1pct;
  m.edge_recall_2pct = q.edge_recall_2pct;
  m.edge_distance_mean = q.edge_distance_mean;
  m.edge_distance_max = q.edge_distance_max;
  m.corner_recall_1pct = q.corner_recall_1pct;
  m.corner_recall_2pct = q.corner_recall_2pct;
}

ShapeMetrics evaluate_shape(const Sample& s, const Reconstruction& r, uint64_t seed) {
  return evaluate_shape(s, r, EvalOptions{.seed = seed});
}

ShapeMetrics evaluate_shape(const Sample& s, const Reconstruction& r, const EvalOptions& options,
                            const SharpCurves* annotated) {
  ShapeMetrics m;
  m.name = s.name;
  const Tensor X = as_tensor(s.V), Y = as_tensor(r.points);
  const ChamferResult cd = chamfer(X, Y, Reduction::Mean);
  m.chamfer_x1e3 = 1e3 * double(cd.loss.item());
  const MatrixX16d Q = vertex_quadrics(s.V, s.F);
  std::vector<float> q(Q.data(), Q.data() + Q.size());
  m.quadric = quadric_loss(matched_points(Y, cd.x_to_y), Tensor::from({1, s.V.rows(), 16}, q), Reduction::PaperSum).item();
  Rng rng(options.seed, 5);
  if (r.patch_F.rows() > 0) m.metro_x10 = 10.0 * metro(s.V, s.F, r.patch_V, r.patch_F, 20000, rng).hausdorff;
  MatrixX3d samples;
  Eigen::VectorXi face;
  sample_surface(s.V, s.F, 2500, rng, samples, face);
  const double diagonal = (s.V.colwise().maxCoeff() - s.V.colwise().minCoeff()).norm();
  m.fscore = f_score(r.points, samples, 0.01 * diagonal).f;
  const MatrixX3d fn = face_normals(s.V, s.F);
  MatrixX3d sample_normals(samples.rows(), 3);
  for (Eigen::Index i = 0; i < samples.rows(); ++i) sample_normals.row(i) = fn.row(face(i));
  if (r.patch_F.rows() > 0)
    m.normal_consistency = normal_consistency(r.points, per_vertex_normals(r.patch_V, r.patch_F), samples, sample_normals);
  add_sharp_metrics(s, r, options, annotated, m);
  return m;
}

double median_defined(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double max_defined(const std::vector<double>& v) {
  double m = std::nan("");
  for (double x : v)
    if (!std::isnan(x) && !(x <= m)) m = x;
  return m;
}

// The values of v that are not NaN.
static std::vector<double> defined(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v)
    if (!std::isnan(x)) out.push_back(x);
  return out;
}

// eval.md's section on the annotations: a row per annotated shape and their mean, the features
// files not used and why; "" when no shape had a features file.
static std::string annotation_section(const std::vector<ShapeMetrics>& rows, const EvalOptions& options) {
  std::vector<const ShapeMetrics*> annotated, noted;
  for (const ShapeMetrics& m : rows) {
    if (m.annotated) annotated.push_back(&m);
    if (!m.annotation_note.empty()) noted.push_back(&m);
  }
  if (annotated.empty() && noted.empty()) return "";
  std::ostringstream md;
  char buf[512];
  md << "\n## Against ABC's sharp-curve annotations\n\n" << annotated.size() << " of " << rows.size()
     << " shapes have an ABC features file that fits (tools/prep/sample_annotation.h).";
  if (!annotated.empty()) {
    md << "\n\n| shape | annotated recall 1% | annotated recall 2% | detector recall 1% | detector recall 2% | "
          "annotated near detector | detector near annotated | segments |\n|---|---|---|---|---|---|---|---|\n";
    std::vector<double> columns[6];
    for (const ShapeMetrics* m : annotated) {
      const double v[6] = {m->annotated_recall_1pct, m->annotated_recall_2pct,       m->edge_recall_1pct,
                           m->edge_recall_2pct,      m->annotated_near_detector_1pct, m->detector_near_annotated_1pct};
      std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %lld |\n", m->name.c_str(), v[0], v[1],
                    v[2], v[3], v[4], v[5], (long long)m->annotated_segments);
      md << buf;
      for (int k = 0; k < 6; ++k)
        if (!std::isnan(v[k])) columns[k].push_back(v[k]);
    }
    double mean[6];
    for (int k = 0; k < 6; ++k) {
      mean[k] = columns[k].empty() ? std::nan("") : 0.0;
      for (double x : columns[k]) mean[k] += x / double(columns[k].size());
    }
    std::snprintf(buf, sizeof buf, "| mean | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | |\n", mean[0], mean[1], mean[2],
                  mean[3], mean[4], mean[5]);
    md << buf;
    std::snprintf(buf, sizeof buf,
                  "\nThe annotation's sharp curves (`sharp: true`; the raw mesh's vertices mapped into the shape's unit "
                  "sphere) are sampled as the detected edges are: each segment between consecutive curve vertices at "
                  "spacing %g of the diagonal. ",
                  options.sharp_spacing);
    md << buf
       << "Annotated recall: the fraction of those samples with a reconstruction point closer than 1% (2%) of the "
          "diagonal; detector recall: the same for the detected edges (edge_recall in eval.csv). Annotated near "
          "detector: the fraction of annotated samples within 1% of the diagonal of a detected-edge sample; detector "
          "near annotated: the fraction of detected-edge samples within 1% of an annotated one. nan: nothing to "
          "count (no annotated or no detected samples); the means skip it.";
  }
  md << "\n";
  if (!noted.empty()) {
    md << "\nFeatures files not used:\n";
    for (const ShapeMetrics* m : noted) md << "- " << m->annotation_note << "\n";
  }
  return md.str();
}

static const char* kEvalCsvHeader =
    "shape,chamfer_x1e3,metro_x10,fscore_1pct,normal_consistency,quadric,"
    "edge_recall_1pct,edge_recall_2pct,edge_distance_mean,edge_distance_max,corner_recall_1pct,corner_recall_2pct,"
    "sharp_edges,corners,annotated_recall_1pct,annotated_recall_2pct,annotated_distance_mean,"
    "annotated_near_detector_1pct,detector_near_annotated_1pct,annotated_segments\n";

std::vector<ShapeMetrics> parse_evaluation(const std::string& csv, const std::string& what) {
  QLOSS_CHECK(csv.compare(0, std::strlen(kEvalCsvHeader), kEvalCsvHeader) == 0, what, ":1: not the header of an eval.csv");
  std::vector<ShapeMetrics> rows;
  size_t at = std::strlen(kEvalCsvHeader);
  for (int line = 2; at < csv.size(); ++line) {
    const size_t end = csv.find('\n', at);
    QLOSS_CHECK(end != std::string::npos, what, ":", line, ": the last line has no end");
    const std::string text = csv.substr(at, end - at);
    at = end + 1;
    // 19 cells after the name, which may hold commas itself: read from the right. The last 6 (the
    // annotation's) are all empty for a shape without one.
    std::vector<std::string> cells(19);
    size_t stop = text.size();
    for (int k = 18; k >= 0; --k) {
      const size_t comma = stop > 0 ? text.rfind(',', stop - 1) : std::string::npos;
      QLOSS_CHECK(comma != std::string::npos, what, ":", line, ": expected a name and 19 cells");
      cells[size_t(k)] = text.substr(comma + 1, stop - comma - 1);
      stop = comma;
    }
    ShapeMetrics m;
    m.name = text.substr(0, stop);
    QLOSS_CHECK(!m.name.empty(), what, ":", line, ": no shape name");
    m.annotated = !cells[13].empty();
    std::vector<double> v(19, 0.0);
    for (size_t k = 0; k < (m.annotated ? 19u : 13u); ++k) {
      char* parsed = nullptr;
      v[k] = std::strtod(cells[k].c_str(), &parsed);
      QLOSS_CHECK(!cells[k].empty() && *parsed == '\0', what, ":", line, ": '", cells[k], "' is not a number");
    }
    for (size_t k = 13; !m.annotated && k < 19; ++k)
      QLOSS_CHECK(cells[k].empty(), what, ":", line, ": an annotation cell without the others");
    double* fields[] = {&m.chamfer_x1e3,       &m.metro_x10,          &m.fscore,           &m.normal_consistency,
                        &m.quadric,            &m.edge_recall_1pct,   &m.edge_recall_2pct, &m.edge_distance_mean,
                        &m.edge_distance_max,  &m.corner_recall_1pct, &m.corner_recall_2pct};
    for (size_t k = 0; k < 11; ++k) *fields[k] = v[k];
    m.sharp_edges = int64_t(v[11]);
    m.corners = int64_t(v[12]);
    double* annotation[] = {&m.annotated_recall_1pct, &m.annotated_recall_2pct, &m.annotated_distance_mean,
                            &m.annotated_near_detector_1pct, &m.detector_near_annotated_1pct};
    for (size_t k = 0; k < 5; ++k) *annotation[k] = v[13 + k];
    m.annotated_segments = int64_t(v[18]);
    rows.push_back(std::move(m));
  }
  QLOSS_CHECK(!rows.empty(), what, ": no shapes");
  return rows;
}

std::string evaluation_summary(const std::vector<ShapeMetrics>& rows) {
  QLOSS_CHECK(!rows.empty(), "evaluation: no shapes");
  auto column = [&](double ShapeMetrics::*f) {
    std::vector<double> v;
    for (const ShapeMetrics& m : rows) v.push_back(m.*f);
    return v;
  };
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
  };
  const auto cd = column(&ShapeMetrics::chamfer_x1e3), metro_v = column(&ShapeMetrics::metro_x10);
  std::ostringstream md;
  char buf[256];
  md << "| metric | median | max | mean |\n|---|---|---|---|\n";
  std::snprintf(buf, sizeof buf, "| Chamfer distance x10^3 | %.4g | %.4g | %.4g |\n| Metro error x10 | %.4g | %.4g | %.4g |\n",
                median_defined(cd), *std::max_element(cd.begin(), cd.end()), mean(cd), median_defined(metro_v),
                *std::max_element(metro_v.begin(), metro_v.end()), mean(metro_v));
  md << buf;
  std::snprintf(buf, sizeof buf, "| F-score at 1%% of the diagonal | %.4g | | %.4g |\n| normal consistency | %.4g | | %.4g |\n",
                median_defined(column(&ShapeMetrics::fscore)), mean(column(&ShapeMetrics::fscore)),
                median_defined(column(&ShapeMetrics::normal_consistency)), mean(column(&ShapeMetrics::normal_consistency)));
  md << buf;
  std::snprintf(buf, sizeof buf, "| quadric loss (sum over vertices) | %.4g | | %.4g |\n", median_defined(column(&ShapeMetrics::quadric)),
                mean(column(&ShapeMetrics::quadric)));
  md << buf;
  // The sharp-feature rows: over the shapes that have the feature (NaN elsewhere).
  auto sharp_row = [&](const char* what, double ShapeMetrics::*f, bool with_max) {
    const std::vector<double> v = defined(column(f));
    if (v.empty()) {
      std::snprintf(buf, sizeof buf, "| %s (0 of %zu shapes) | n/a | | n/a |\n", what, rows.size());
    } else if (with_max) {
      std::snprintf(buf, sizeof buf, "| %s (%zu of %zu shapes) | %.4g | %.4g | %.4g |\n", what, v.size(), rows.size(), median_defined(v),
                    *std::max_element(v.begin(), v.end()), mean(v));
    } else {
      std::snprintf(buf, sizeof buf, "| %s (%zu of %zu shapes) | %.4g | | %.4g |\n", what, v.size(), rows.size(),
                    median_defined(v), mean(v));
    }
    md << buf;
  };
  sharp_row("sharp-edge recall at 1% of the diagonal", &ShapeMetrics::edge_recall_1pct, false);
  sharp_row("sharp-edge recall at 2% of the diagonal", &ShapeMetrics::edge_recall_2pct, false);
  sharp_row("sharp-edge distance, mean over samples", &ShapeMetrics::edge_distance_mean, true);
  sharp_row("sharp-edge distance, max over samples", &ShapeMetrics::edge_distance_max, true);
  sharp_row("corner recall at 1% of the diagonal", &ShapeMetrics::corner_recall_1pct, false);
  sharp_row("corner recall at 2% of the diagonal", &ShapeMetrics::corner_recall_2pct, false);
  return md.str();
}

void write_evaluation(const std::vector<ShapeMetrics>& rows, const std::string& out_dir, const std::string& title,
                      const EvalOptions& options) {
  QLOSS_CHECK(!rows.empty(), "evaluation: no shapes");
  std::filesystem::create_directories(out_dir);
  const std::string csv_path = out_dir + "/eval.csv", md_path = out_dir + "/eval.md";
  std::ostringstream csv;
  csv << kEvalCsvHeader;
  char buf[256];
  for (const ShapeMetrics& m : rows) {
    std::snprintf(buf, sizeof buf, "%s,%.6g,%.6g,%.6g,%.6g,%.6g", m.name.c_str(), m.chamfer_x1e3, m.metro_x10, m.fscore,
                  m.normal_consistency, m.quadric);
    csv << buf;
    std::snprintf(buf, sizeof buf, ",%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%lld,%lld", m.edge_recall_1pct, m.edge_recall_2pct,
                  m.edge_distance_mean, m.edge_distance_max, m.corner_recall_1pct, m.corner_recall_2pct,
                  (long long)m.sharp_edges, (long long)m.corners);
    csv << buf;
    std::snprintf(buf, sizeof buf, ",%.6g,%.6g,%.6g,%.6g,%.6g,%lld", m.annotated_recall_1pct, m.annotated_recall_2pct,
                  m.annotated_distance_mean, m.annotated_near_detector_1pct, m.detector_near_annotated_1pct,
                  (long long)m.annotated_segments);
    csv << (m.annotated ? buf : ",,,,,,") << "\n";  // six empty cells without an annotation
  }
  write_file_atomically(csv_path, csv.str());
  std::ostringstream md;
  md << "# " << title << "\n\n" << rows.size() << " shapes.\n\n" << evaluation_summary(rows);
  md << "\nConventions: Chamfer = mean squared nearest-neighbour distance input→output plus output→input "
        "(2500 points each), x10^3. Metro = symmetric Hausdorff distance between the input mesh and the "
        "reconstructed AtlasNet patch meshes (20000 area-uniform samples per surface plus all vertices), x10. "
        "F-score: reconstruction points against 2500 samples of the input surface at 1% of the input's "
        "bounding-box diagonal. Shapes are normalised into the unit sphere. Per-shape values: eval.csv.\n";
  char sharp_text[640];
  std::snprintf(sharp_text, sizeof sharp_text,
                "\nSharp features: an edge of the input mesh is sharp when its two faces meet at a dihedral angle "
                "(between their normals) of at least %g degrees; boundary and non-manifold edges are sharp too, "
                "zero-area faces are ignored. Corners are vertices with 3 or more sharp edges. Every sharp edge is "
                "sampled at spacing %g of the input's bounding-box diagonal (ceil(length / spacing) segment "
                "midpoints). ",
                options.sharp_angle_deg, options.sharp_spacing);
  md << sharp_text
     << "Recall at tau: the fraction of edge samples (corners) with a reconstruction point closer than tau, "
        "tau = 1% and 2% of the diagonal; distance: from each edge sample to the nearest reconstruction point, "
        "in the unit sphere's units. A shape without sharp edges (corners) has no such values (nan in eval.csv); "
        "each row says over how many shapes it is taken.\n"
     << annotation_section(rows, options);
  write_file_atomically(md_path, md.str());
}

}  // namespace qloss
