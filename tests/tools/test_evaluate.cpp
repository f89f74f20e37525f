// test_evaluate.cpp: qloss eval's per-shape sharp-feature metrics and how eval.csv / eval.md
// report them (appended columns, NaN for shapes without the feature, rows that say how many
// shapes they cover), and eval.csv read back (parse_evaluation).
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/io/file_bytes.h"
#include "geometry/sharp_edges.h"
#include "tests/geometry/mesh_fixtures.h"
#include "tests/test_util.h"
#include "tools/train/evaluate.h"

namespace qloss::test {

TEST_CASE("evaluate_shape: sharp-edge recall and counts, NaN without sharp edges, eval.csv and eval.md") {
  Sample cube{"cube", {}, {}, {}};
  unit_cube(cube.V, cube.F);
  cube.V.array() -= 0.5;
  const SharpSamples s = sharp_edge_samples(cube.V, sharp_edges(cube.V, cube.F), 0.005 * bounding_box_diagonal(cube.V));
  Reconstruction r;
  r.points.resize(s.points.rows() + 8, 3);
  r.points << s.points, s.corners;  // every sample and corner reached; no patch meshes
  const ShapeMetrics m = evaluate_shape(cube, r, EvalOptions{});
  CHECK(m.sharp_edges == 12);
  CHECK(m.corners == 8);
  CHECK(m.edge_recall_1pct == 1.0);
  CHECK(m.edge_recall_2pct == 1.0);
  CHECK(m.edge_distance_max == 0.0);  // the very samples eval takes
  CHECK(m.corner_recall_1pct == 1.0);
  Reconstruction half = r;
  half.points = r.points.topRows(r.points.rows() / 2);
  const ShapeMetrics h = evaluate_shape(cube, half, 0);
  CHECK(h.edge_recall_1pct > 0.3);
  CHECK(h.edge_recall_1pct < 0.7);
  // Above 90 degrees the cube has no sharp edges: NaN, and no counts.
  const ShapeMetrics none = evaluate_shape(cube, r, EvalOptions{.sharp_angle_deg = 91.0});
  CHECK(none.sharp_edges == 0);
  CHECK(std::isnan(none.edge_recall_1pct));
  CHECK(std::isnan(none.edge_distance_mean));
  CHECK(std::isnan(none.corner_recall_2pct));
  const std::string dir = temp_dir("evaluate");
  write_evaluation({m, none}, dir, "test", EvalOptions{.sharp_angle_deg = 91.0});
  const std::string csv = read_file_bytes(dir + "/eval.csv"), md = read_file_bytes(dir + "/eval.md");
  CHECK(csv.rfind("shape,chamfer_x1e3,metro_x10,fscore_1pct,normal_consistency,quadric,edge_recall_1pct,edge_recall_2pct,"
                  "edge_distance_mean,edge_distance_max,corner_recall_1pct,corner_recall_2pct,sharp_edges,corners,"
                  "annotated_recall_1pct,annotated_recall_2pct,annotated_distance_mean,annotated_near_detector_1pct,"
                  "detector_near_annotated_1pct,annotated_segments\n",
                  0) == 0);
  CHECK(csv.find(",1,1,") != std::string::npos);
  CHECK(csv.find(",nan,nan,nan,nan,nan,nan,0,0,,,,,,\n") != std::string::npos);  // no annotation: empty cells
  CHECK(md.find("| sharp-edge recall at 1% of the diagonal (1 of 2 shapes) | 1 | | 1 |") != std::string::npos);
  CHECK(md.find("| corner recall at 2% of the diagonal (1 of 2 shapes) |") != std::string::npos);
  CHECK(md.find("at least 91 degrees") != std::string::npos);
}

TEST_CASE("parse_evaluation reads back what write_evaluation wrote, names with commas and nan included") {
  ShapeMetrics a{.name = "part, 1", .chamfer_x1e3 = 1.0 / 3.0, .metro_x10 = 2.5, .quadric = 123456.789, .sharp_edges = 12};
  ShapeMetrics b{.name = "b", .edge_recall_1pct = std::nan(""), .corners = 3};
  b.annotated = true;  // an annotated shape's six cells are read back too
  b.annotated_recall_1pct = 0.25;
  b.detector_near_annotated_1pct = std::nan("");
  b.annotated_segments = 7;
  const std::string dir = temp_dir("evaluate_parse");
  write_evaluation({a, b}, dir, "test");
  const std::string csv = read_file_bytes(dir + "/eval.csv");
  const std::vector<ShapeMetrics> back = parse_evaluation(csv, "eval.csv");
  REQUIRE(back.size() == 2);
  CHECK(back[0].name == "part, 1");
  CHECK(back[0].chamfer_x1e3 == 0.333333);  // as written: 6 significant digits
  CHECK(back[0].metro_x10 == 2.5);
  CHECK(back[0].quadric == 123457.0);
  CHECK(back[0].sharp_edges == 12);
  CHECK(back[1].name == "b");
  CHECK(std::isnan(back[1].edge_recall_1pct));
  CHECK(back[1].corners == 3);
  CHECK_FALSE(back[0].annotated);
  CHECK(back[1].annotated);
  CHECK(back[1].annotated_recall_1pct == 0.25);
  CHECK(std::isnan(back[1].detector_near_annotated_1pct));
  CHECK(back[1].annotated_segments == 7);
  // Writing the parsed rows again gives the same bytes.
  write_evaluation(back, dir, "test");
  CHECK(read_file_bytes(dir + "/eval.csv") == csv);
  // Damage names the line.
  auto error_of = [](const std::string& text) {
    try {
      parse_evaluation(text, "e.csv");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string header = csv.substr(0, csv.find('\n') + 1);
  CHECK(error_of("shape,x\n").find("e.csv:1: not the header") != std::string::npos);
  CHECK(error_of(header + "a,1,2\n").find("e.csv:2: expected a name and 19 cells") != std::string::npos);
  CHECK(error_of(csv + "c,1,2,3,4,5,6,7,8,9,10,x,0,0,,,,,,\n").find("e.csv:4: 'x' is not a number") != std::string::npos);
  CHECK(error_of(csv + "c,1,2,3,4,5,6,7,8,9,10,11,0,0,,,,,,1\n").find("e.csv:4: an annotation cell without") !=
        std::string::npos);
  CHECK(error_of(csv.substr(0, csv.size() - 1)).find("e.csv:3: the last line has no end") != std::string::npos);
  CHECK(error_of(header).find("e.csv: no shapes") != std::string::npos);
}

}  // namespace qloss::test
