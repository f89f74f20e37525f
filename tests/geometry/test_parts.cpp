// test_parts.cpp: the procedural parts are valid solids, deterministic and CAD-like.
//
// Validity is checked from first principles on every kind and several seeds: each directed edge
// once with its reverse present (closed, edge-manifold, consistently oriented), each vertex's
// faces one fan (vertex-manifold), positive volume (outward), one component, no repeated
// vertices, no degenerate faces. CAD-likeness: sharp creases (dihedral angles over 60 degrees)
// on every kind but the all-round filleted box, many gently curved edges on the turned kinds.
// triangulate_profile is checked on its own: area, boundary, edge lengths, local Delaunay.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "geometry/connected_components.h"
#include "geometry/normals.h"
#include "geometry/parts/parts.h"
#include "geometry/parts/parts_profile.h"
#include "geometry/parts/triangulate_profile.h"

using namespace qloss;

namespace {

const std::set<std::string> kTurned = {"flange", "washer", "stepped_shaft", "bushing", "pulley"};

using Edge = std::pair<int, int>;

// Each directed edge of F and the face that holds it; a repeated directed edge fails the test.
std::map<Edge, int> directed_edges(const MatrixX3i& F) {
  std::map<Edge, int> edges;
  int repeats = 0;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) repeats += !edges.emplace(Edge(F(f, k), F(f, (k + 1) % 3)), f).second;
  CHECK(repeats == 0);
  return edges;
}

// Every face around each vertex in one fan: the edges opposite the vertex chain into one cycle.
bool vertex_manifold(const MatrixX3i& F, Eigen::Index vertex_count) {
  std::vector<std::map<int, int>> link(static_cast<size_t>(vertex_count));  // v: next corner -> the one after
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (!link[F(f, k)].emplace(F(f, (k + 1) % 3), F(f, (k + 2) % 3)).second) return false;
  for (const std::map<int, int>& fan : link) {
    if (fan.empty()) return false;  // an unused vertex
    size_t steps = 0;
    int at = fan.begin()->first;
    do {
      const auto next = fan.find(at);
      if (next == fan.end()) return false;
      at = next->second, ++steps;
    } while (at != fan.begin()->first && steps <= fan.size());
    if (steps != fan.size()) return false;
  }
  return true;
}

double signed_volume(const MatrixX3d& V, const MatrixX3i& F) {
  double six = 0;
  for (int f = 0; f < F.rows(); ++f) six += V.row(F(f, 0)).dot(V.row(F(f, 1)).cross(V.row(F(f, 2))));
  return six / 6;
}

// The smallest corner angle of any face, in degrees.
double smallest_angle(const MatrixX3d& V, const MatrixX3i& F) {
  double smallest = 180;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d u = V.row(F(f, (k + 1) % 3)) - V.row(F(f, k));
      const Eigen::RowVector3d w = V.row(F(f, (k + 2) % 3)) - V.row(F(f, k));
      smallest = std::min(smallest, std::atan2(u.cross(w).norm(), u.dot(w)) * 180 / M_PI);
    }
  return smallest;
}

void check_solid(const MatrixX3d& V, const MatrixX3i& F) {
  const std::map<Edge, int> edges = directed_edges(F);
  int unmatched = 0;
  for (const auto& [e, f] : edges) unmatched += !edges.count(Edge(e.second, e.first));
  CHECK(unmatched == 0);
  CHECK(vertex_manifold(F, V.rows()));
  CHECK(signed_volume(V, F) > 0);
  Eigen::VectorXi C;
  CHECK(connected_components(F, C) == 1);
  std::vector<std::array<double, 3>> rows(size_t(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) rows[size_t(i)] = {V(i, 0), V(i, 1), V(i, 2)};
  std::sort(rows.begin(), rows.end());
  CHECK(std::adjacent_find(rows.begin(), rows.end()) == rows.end());
  CHECK(smallest_angle(V, F) > 0.5);
}

// Dihedral angles (degrees between face normals) across every edge, once per edge.
std::vector<double> dihedral_angles(const MatrixX3d& V, const MatrixX3i& F) {
  const MatrixX3d N = face_normals(V, F);
  const std::map<Edge, int> edges = directed_edges(F);
  std::vector<double> angles;
  for (const auto& [e, f] : edges) {
    const auto twin = edges.find(Edge(e.second, e.first));
    if (e.first < e.second && twin != edges.end())
      angles.push_back(std::acos(std::clamp(N.row(f).dot(N.row(twin->second)), -1.0, 1.0)) * 180 / M_PI);
  }
  return angles;
}

bool same_bits(const MatrixX3d& A, const MatrixX3d& B) {
  return A.rows() == B.rows() && std::memcmp(A.data(), B.data(), sizeof(double) * size_t(A.size())) == 0;
}

}  // namespace

TEST_CASE("parts: every kind is a closed, manifold, outward, connected solid without slivers") {
  for (const std::string& kind : part_kinds())
    for (const uint64_t seed : {2, 3, 77}) {
      CAPTURE(kind);
      CAPTURE(seed);
      MatrixX3d V;
      MatrixX3i F;
      make_part({kind, seed}, V, F);
      check_solid(V, F);
      CHECK(V.rows() >= 5000);
      CHECK(V.rows() <= 20000);
    }
}

TEST_CASE("parts: the 64 default parts are valid solids with 5k to 20k vertices") {
  for (const PartRecipe& recipe : default_part_recipes(64, 1)) {
    CAPTURE(part_recipe_line(recipe));
    MatrixX3d V;
    MatrixX3i F;
    make_part(recipe, V, F);
    check_solid(V, F);
    CHECK(V.rows() >= 5000);
    CHECK(V.rows() <= 20000);
  }
}

TEST_CASE("parts: the vertex budget scales the tessellation") {
  for (const std::string& kind : part_kinds()) {
    CAPTURE(kind);
    MatrixX3d V;
    MatrixX3i F;
    make_part({kind, 5, 2000}, V, F);
    CHECK(V.rows() >= 1000);
    CHECK(V.rows() <= 5000);
    check_solid(V, F);
  }
}

TEST_CASE("parts: a recipe gives bit-identical meshes, and seeds give different parts") {
  for (const std::string& kind : part_kinds()) {
    CAPTURE(kind);
    MatrixX3d V1, V2, V3;
    MatrixX3i F1, F2, F3;
    make_part({kind, 11}, V1, F1);
    make_part({kind, 11}, V2, F2);
    make_part({kind, 12}, V3, F3);
    CHECK(same_bits(V1, V2));
    CHECK(F1 == F2);
    CHECK(!same_bits(V1, V3));
  }
}

TEST_CASE("parts: sharp creases on all but the filleted box, gentle curvature on turned kinds") {
  for (const std::string& kind : part_kinds()) {
    CAPTURE(kind);
    MatrixX3d V;
    MatrixX3i F;
    make_part({kind, 3}, V, F);
    const std::vector<double> angles = dihedral_angles(V, F);
    const auto sharp = std::count_if(angles.begin(), angles.end(), [](double a) { return a > 60; });
    const auto curved =
        std::count_if(angles.begin(), angles.end(), [](double a) { return a > 0.5 && a < 30; });
    if (kind == "filleted_box") {
      CHECK(sharp == 0);  // every edge is rounded: at most 45 degrees between neighbours
      CHECK(curved > 200);
    } else {
      CHECK(sharp >= 48);  // walls meet caps at right angles; a turned part has a sharp ring
    }
    if (kTurned.count(kind)) CHECK(curved > 500);
  }
}

TEST_CASE("parts: default recipes cycle through every kind with distinct seeds") {
  const std::vector<PartRecipe> recipes = default_part_recipes(2 * int(part_kinds().size()), 9);
  std::set<uint64_t> seeds;
  for (size_t i = 0; i < recipes.size(); ++i) {
    CHECK(recipes[i].kind == part_kinds()[i % part_kinds().size()]);
    CHECK(recipes[i].vertices == 8000);
    seeds.insert(recipes[i].seed);
  }
  CHECK(seeds.size() == recipes.size());
  CHECK(default_part_recipes(5, 9)[4].seed == recipes[4].seed);
  CHECK(default_part_recipes(5, 10)[4].seed != recipes[4].seed);
}

TEST_CASE("parts: a recipe line round-trips, and bad lines are refused by name") {
  for (const PartRecipe& r : default_part_recipes(24, 3)) {
    const PartRecipe back = parse_part_recipe(part_recipe_line(r));
    CHECK(back.kind == r.kind);
    CHECK(back.seed == r.seed);
    CHECK(back.vertices == r.vertices);
  }
  CHECK(part_recipe_line({"flange", 18446744073709551615ull, 3000}) ==
        "kind=flange seed=18446744073709551615 vertices=3000");
  const PartRecipe spaced = parse_part_recipe("  seed=4   kind=washer ");
  CHECK(spaced.kind == "washer");
  CHECK(spaced.seed == 4);
  CHECK(spaced.vertices == 8000);
  CHECK_THROWS_WITH_AS(parse_part_recipe("kind=gizmo seed=1"), doctest::Contains("unknown kind 'gizmo'"),
                       Error);
  CHECK_THROWS_WITH_AS(parse_part_recipe("kind=plate seed=-1"), doctest::Contains("seed=-1"), Error);
  CHECK_THROWS_WITH_AS(parse_part_recipe("kind=plate seed=1x"), doctest::Contains("seed=1x"), Error);
  CHECK_THROWS_WITH_AS(parse_part_recipe("kind=plate seed=1 colour=red"), doctest::Contains("colour=red"),
                       Error);
  CHECK_THROWS_WITH_AS(parse_part_recipe("kind=plate"), doctest::Contains("seed="), Error);
  MatrixX3d V;
  MatrixX3i F;
  CHECK_THROWS_WITH_AS(make_part({"gizmo", 1}, V, F), doctest::Contains("plate"), Error);
  CHECK_THROWS_WITH_AS(make_part({"plate", 1, 10}, V, F), doctest::Contains("500"), Error);
}

TEST_CASE("parts: triangulate_profile fills a polygon with holes, Delaunay, within max_edge") {
  // A 4 by 2 rectangle (resampled) with a column of three round holes sharing their rightmost x
  // and a square hole: the case where a careless bridge walls a hole in.
  Polyline2 outline = resample_polyline({{-2, -1}, {2, -1}, {2, 1}, {-2, 1}}, 0.1, true);
  std::vector<Polyline2> loops = {outline};
  double area = loop_area(outline);
  for (const double y : {-0.6, 0.0, 0.6}) loops.push_back(reversed(circle_loop({0.5, y}, 0.2, 0.05)));
  loops.push_back(
      reversed(resample_polyline({{-1.5, -0.3}, {-0.9, -0.3}, {-0.9, 0.3}, {-1.5, 0.3}}, 0.1, true)));
  size_t boundary = 0;
  for (size_t l = 1; l < loops.size(); ++l) area += loop_area(loops[l]);
  for (const Polyline2& loop : loops) boundary += loop.size();
  MatrixX2d P;
  MatrixX3i T;
  const double max_edge = 0.08;
  triangulate_profile(loops, max_edge, P, T);

  // The loop points come first, in order.
  size_t row = 0;
  for (const Polyline2& loop : loops)
    for (const Eigen::Vector2d& p : loop) CHECK(P.row(Eigen::Index(row++)) == p.transpose());
  CHECK(size_t(P.rows()) > boundary + 500);  // interior points were added

  // Counter-clockwise triangles covering exactly the area; the boundary edges are the loop edges.
  auto corner = [&](int t, int k) { return Eigen::Vector2d(P.row(T(t, k)).transpose()); };
  double covered = 0;
  for (int t = 0; t < T.rows(); ++t) {
    const Eigen::Vector2d a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    const double twice = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    CHECK(twice > 0);
    covered += twice / 2;
  }
  CHECK(covered == doctest::Approx(area).epsilon(1e-12));
  std::map<Edge, int> edges;
  for (int t = 0; t < T.rows(); ++t)
    for (int k = 0; k < 3; ++k) CHECK(edges.emplace(Edge(T(t, k), T(t, (k + 1) % 3)), 3 * t + k).second);
  std::set<Edge> open, expected;
  for (const auto& [e, s] : edges)
    if (!edges.count(Edge(e.second, e.first))) open.insert(e);
  int first = 0;
  for (const Polyline2& loop : loops) {
    for (int i = 0; i < int(loop.size()); ++i)
      expected.insert(Edge(first + i, first + (i + 1) % int(loop.size())));
    first += int(loop.size());
  }
  CHECK(open == expected);

  // Interior edges within max_edge; no far corner inside a triangle's circumcircle (beyond
  // rounding: the points of a circle are cocircular).
  int long_edges = 0, not_delaunay = 0;
  for (const auto& [e, s] : edges) {
    const auto twin = edges.find(Edge(e.second, e.first));
    if (twin == edges.end()) continue;
    long_edges += (P.row(e.first) - P.row(e.second)).norm() > max_edge * (1 + 1e-12);
    const int t = s / 3, u = twin->second / 3;
    const Eigen::Vector2d a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    const Eigen::Vector2d d = corner(u, (twin->second % 3 + 2) % 3);
    Eigen::Matrix3d M;
    M << (a - d).x(), (a - d).y(), (a - d).squaredNorm(), (b - d).x(), (b - d).y(), (b - d).squaredNorm(),
        (c - d).x(), (c - d).y(), (c - d).squaredNorm();
    not_delaunay += M.determinant() > 1e-9 * std::pow(max_edge, 4);
  }
  CHECK(long_edges == 0);
  CHECK(not_delaunay == 0);

  CHECK_THROWS_AS(triangulate_profile({reversed(outline)}, max_edge, P, T), Error);  // clockwise outline
}
