// triangulate_profile.cpp: bridging, ear clipping, boundary insertion, Lawson flips, refinement.
//
// Predicates are plain doubles with tolerances relative to the size of the points they compare
// (turn, in_circle): nearly collinear counts as collinear, nearly cocircular as not inside. Every
// decision that could break the triangulation (an ear, a bridge, a flip) is only taken when the
// tolerant predicate says it is clearly safe, so rounding can cost quality but never validity.
#include "geometry/parts/triangulate_profile.h"

#include <algorithm>
#include <array>
#include <map>
#include <numeric>
#include <queue>
#include <tuple>

#include "core/error.h"

namespace qloss {

namespace {

using Vec2 = Eigen::Vector2d;
using Tri = std::array<int, 3>;

// Twice the signed area of abc: > 0 when a, b, c turn counter-clockwise.
double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// The sign of orient(a, b, c), 0 within a tolerance relative to the triangle's size.
int turn(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double o = orient(a, b, c);
  const double tol = 1e-12 * ((b - a).squaredNorm() + (c - a).squaredNorm());
  return o > tol ? 1 : (o < -tol ? -1 : 0);
}

// p, already known to be on the line ab, lies within the segment (with a small margin).
bool within(const Vec2& a, const Vec2& b, const Vec2& p) {
  const double margin = 1e-9 * (b - a).norm();
  return p.x() >= std::min(a.x(), b.x()) - margin && p.x() <= std::max(a.x(), b.x()) + margin &&
         p.y() >= std::min(a.y(), b.y()) - margin && p.y() <= std::max(a.y(), b.y()) + margin;
}

// The closed segments ab and cd share a point: they cross, touch or overlap.
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int s1 = turn(a, b, c), s2 = turn(a, b, d), s3 = turn(c, d, a), s4 = turn(c, d, b);
  if (s1 * s2 < 0 && s3 * s4 < 0) return true;
  return (s1 == 0 && within(a, b, c)) || (s2 == 0 && within(a, b, d)) || (s3 == 0 && within(c, d, a)) ||
         (s4 == 0 && within(c, d, b));
}

// p is inside the counter-clockwise triangle abc or on its boundary.
bool in_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return turn(a, b, p) >= 0 && turn(b, c, p) >= 0 && turn(c, a, p) >= 0;
}

// d is inside the circumcircle of the counter-clockwise triangle abc, clearly: the determinant
// scales with length^4, so the tolerance does too.
bool in_circle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Vec2 ad = a - d, bd = b - d, cd = c - d;
  const double det = ad.squaredNorm() * (bd.x() * cd.y() - cd.x() * bd.y()) +
                     bd.squaredNorm() * (cd.x() * ad.y() - ad.x() * cd.y()) +
                     cd.squaredNorm() * (ad.x() * bd.y() - bd.x() * ad.y());
  const double s = std::max({ad.squaredNorm(), bd.squaredNorm(), cd.squaredNorm()});
  return det > 1e-10 * s * s;
}

// The direction from q to m points into the polygon at q, whose neighbours on the
// counter-clockwise polygon are a (before) and b (after): left of both edges at a convex
// corner, left of either at a straight or reflex one.
bool into_polygon(const Vec2& a, const Vec2& q, const Vec2& b, const Vec2& m) {
  const bool left_in = turn(a, q, m) > 0, left_out = turn(q, b, m) > 0;
  return turn(a, q, b) > 0 ? left_in && left_out : left_in || left_out;
}

// Joins the holes into the outline, rightmost hole first: the hole's rightmost point m is
// bridged to the nearest point q (preferably right of m) of the polygon so far that it sees
// (the segment m q points into the polygon at q and meets no other edge), and the hole is
// spliced in after q as q, m, ..., m, q. A point that already ends a bridge appears more than
// once; the wedge test picks the copy whose corner the new bridge leaves from (Eberly, 2002).
// loops[l]: the indices into p of loop l, loops[0] the outline.
std::vector<int> bridge_holes(const std::vector<Vec2>& p, const std::vector<std::vector<int>>& loops) {
  std::vector<int> polygon = loops[0];
  auto rightmost = [&](size_t h) {
    return *std::max_element(loops[h].begin(), loops[h].end(),
                             [&](int i, int j) { return p[i].x() < p[j].x(); });
  };
  std::vector<size_t> order(loops.size() - 1);
  std::iota(order.begin(), order.end(), size_t(1));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t g, size_t h) { return p[rightmost(g)].x() > p[rightmost(h)].x(); });
  std::vector<char> merged(loops.size(), 0);
  for (const size_t h : order) {
    const int m = rightmost(h);
    const size_t n = polygon.size();
    auto visible = [&](size_t i) {
      const int q = polygon[i];
      if (!into_polygon(p[polygon[(i + n - 1) % n]], p[q], p[polygon[(i + 1) % n]], p[m])) return false;
      auto meets = [&](int a, int b) {
        return a != m && b != m && a != q && b != q && segments_meet(p[m], p[q], p[a], p[b]);
      };
      for (size_t j = 0; j < n; ++j)
        if (meets(polygon[j], polygon[(j + 1) % n])) return false;
      for (size_t g = 1; g < loops.size(); ++g)
        for (size_t j = 0; !merged[g] && j < loops[g].size(); ++j)
          if (meets(loops[g][j], loops[g][(j + 1) % loops[g].size()])) return false;
      return true;
    };
    // Points right of m first (the hole itself cannot hide them), nearest first.
    std::vector<size_t> candidates(n);
    std::iota(candidates.begin(), candidates.end(), size_t(0));
    auto key = [&](size_t i) {
      return std::pair(p[polygon[i]].x() <= p[m].x(), (p[polygon[i]] - p[m]).squaredNorm());
    };
    std::stable_sort(candidates.begin(), candidates.end(),
                     [&](size_t i, size_t j) { return key(i) < key(j); });
    const auto at = std::find_if(candidates.begin(), candidates.end(), visible);
    QLOSS_CHECK(at != candidates.end(), "triangulate_profile: hole ", h, " sees no point of the outline");
    const std::vector<int>& hole = loops[h];
    const size_t start = std::find(hole.begin(), hole.end(), m) - hole.begin();
    std::vector<int> splice;
    for (size_t k = 0; k <= hole.size(); ++k) splice.push_back(hole[(start + k) % hole.size()]);
    splice.push_back(polygon[*at]);
    merged[h] = 1;
    polygon.insert(polygon.begin() + std::ptrdiff_t(*at) + 1, splice.begin(), splice.end());
  }
  return polygon;
}

// Cuts the counter-clockwise polygon (indices into p, holes bridged in) into triangles: an ear
// is a strictly convex corner whose triangle holds no other point, not even on its boundary.
// Points on straight runs (turning by 0) are never ears themselves; they go when a neighbour's
// ear takes them as a corner. Such an ear always exists (any triangulation has two ears, and
// no ear's apex can be straight), so the search fails only on bad input: loops that cross or
// touch, or points closer together than the tolerances.
std::vector<Tri> clip_ears(const std::vector<Vec2>& p, const std::vector<int>& polygon) {
  const int n = int(polygon.size());
  std::vector<int> prev(n), next(n);
  for (int i = 0; i < n; ++i) prev[i] = (i + n - 1) % n, next[i] = (i + 1) % n;
  auto is_ear = [&](int i) {
    const int a = polygon[prev[i]], b = polygon[i], c = polygon[next[i]];
    if (turn(p[a], p[b], p[c]) <= 0) return false;
    for (int j = next[next[i]]; j != prev[i]; j = next[j]) {
      const int q = polygon[j];
      if (q != a && q != b && q != c && in_triangle(p[q], p[a], p[b], p[c])) return false;
    }
    return true;
  };
  std::vector<Tri> ears;
  int i = 0;  // always a corner still in the polygon
  for (int left = n, misses = 0; left > 3;) {
    if (is_ear(i)) {
      ears.push_back({polygon[prev[i]], polygon[i], polygon[next[i]]});
      next[prev[i]] = next[i], prev[next[i]] = prev[i];
      i = next[i], --left, misses = 0;
    } else {
      i = next[i];
      QLOSS_CHECK(++misses <= left, "triangulate_profile: no ear to clip with ", left, " points left");
    }
  }
  const Tri final_ear = {polygon[prev[i]], polygon[i], polygon[next[i]]};
  QLOSS_CHECK(turn(p[final_ear[0]], p[final_ear[1]], p[final_ear[2]]) > 0,
              "triangulate_profile: the last ear is degenerate");
  ears.push_back(final_ear);
  return ears;
}

// A triangulation with neighbours: nbr[t][k] is the triangle across the edge from tri[t][k] to
// tri[t][k + 1 mod 3], or -1 on the boundary. split and flip record the edges that may have
// stopped being Delaunay (pending) and the triangles they changed (touched).
struct Triangulation {
  std::vector<Vec2> p;
  std::vector<Tri> tri, nbr;
  std::vector<std::pair<int, int>> pending;  // (t, k) edges to check
  std::vector<int> touched;

  int slot(int t, int a, int b) const {  // k with edge k of t running a -> b
    for (int k = 0; k < 3; ++k)
      if (tri[t][k] == a && tri[t][(k + 1) % 3] == b) return k;
    fail("triangulate_profile: lost the edge ", a, " -> ", b, " of triangle ", t);
  }

  // The neighbour of t (if any) across its edge a -> b changes from `from` to `to`.
  void retarget(int t, int a, int b, int from, int to) {
    if (t < 0) return;
    int& n = nbr[t][slot(t, a, b)];
    QLOSS_CHECK(n == from, "triangulate_profile: broken neighbour links at triangle ", t);
    n = to;
  }

  // Splits edge k of t = (a, b, c) at point m on it: (a, m, c), (m, b, c) and, across the edge,
  // u = (b, a, d) becomes (b, m, d), (m, a, d). Returns the index of (m, b, c).
  int split(int t, int k, int m) {
    const int a = tri[t][k], b = tri[t][(k + 1) % 3], c = tri[t][(k + 2) % 3];
    const int u = nbr[t][k], n_bc = nbr[t][(k + 1) % 3], n_ca = nbr[t][(k + 2) % 3];
    const int t2 = int(tri.size());
    tri[t] = {a, m, c};
    tri.push_back({m, b, c});
    if (u < 0) {
      nbr[t] = {-1, t2, n_ca};
      nbr.push_back({-1, n_bc, t});
    } else {
      const int j = slot(u, b, a), d = tri[u][(j + 2) % 3];
      const int n_ad = nbr[u][(j + 1) % 3], n_db = nbr[u][(j + 2) % 3], u2 = t2 + 1;
      tri[u] = {b, m, d};
      tri.push_back({m, a, d});
      nbr[t] = {u2, t2, n_ca};
      nbr.push_back({u, n_bc, t});
      nbr[u] = {t2, u2, n_db};
      nbr.push_back({t, n_ad, u});
      retarget(n_ad, d, a, u, u2);
      pending.insert(pending.end(), {{u, 2}, {u2, 1}});
      touched.insert(touched.end(), {u, u2});
    }
    retarget(n_bc, c, b, t, t2);
    pending.insert(pending.end(), {{t, 2}, {t2, 1}});
    touched.insert(touched.end(), {t, t2});
    return t2;
  }

  // Edge k of t = (a, b, c) is fine as it is: on the boundary, or the far corner d of the
  // neighbour (b, a, d) is not inside abc's circumcircle, or the quad a d b c is not convex.
  bool legal(int t, int k) const {
    const int u = nbr[t][k];
    if (u < 0) return true;
    const int a = tri[t][k], b = tri[t][(k + 1) % 3], c = tri[t][(k + 2) % 3];
    const int d = tri[u][(slot(u, b, a) + 2) % 3];
    if (turn(p[a], p[d], p[c]) <= 0 || turn(p[d], p[b], p[c]) <= 0) return true;
    return !in_circle(p[a], p[b], p[c], p[d]);
  }

  // Replaces the diagonal a b of the quad t = (a, b, c), u = (b, a, d) with c d.
  void flip(int t, int k) {
    const int a = tri[t][k], b = tri[t][(k + 1) % 3], c = tri[t][(k + 2) % 3];
    const int u = nbr[t][k], j = slot(u, b, a), d = tri[u][(j + 2) % 3];
    const int n_bc = nbr[t][(k + 1) % 3], n_ca = nbr[t][(k + 2) % 3];
    const int n_ad = nbr[u][(j + 1) % 3], n_db = nbr[u][(j + 2) % 3];
    tri[t] = {a, d, c};
    nbr[t] = {n_ad, u, n_ca};
    tri[u] = {d, b, c};
    nbr[u] = {n_db, n_bc, t};
    retarget(n_bc, c, b, t, u);
    retarget(n_ad, d, a, u, t);
    pending.insert(pending.end(), {{t, 0}, {t, 2}, {u, 0}, {u, 1}});
    touched.insert(touched.end(), {t, u});
  }

  // Lawson's algorithm: flip pending edges until every edge is legal.
  void legalize() {
    while (!pending.empty()) {
      const auto [t, k] = pending.back();
      pending.pop_back();
      if (!legal(t, k)) flip(t, k);
    }
  }

  // Splits the longest interior edge at its midpoint while any is longer than max_edge. Stale
  // queue entries (edges that a split or flip removed) are skipped: every changed triangle is
  // offered again, so each live edge has a current entry.
  void refine(double max_edge, size_t max_points) {
    using Item = std::tuple<double, int, int, int, int>;  // squared length, a, b, t, k
    std::priority_queue<Item> queue;
    auto offer = [&](int t) {
      for (int k = 0; k < 3; ++k) {
        const int a = tri[t][k], b = tri[t][(k + 1) % 3];
        const double length2 = (p[b] - p[a]).squaredNorm();
        if (nbr[t][k] >= 0 && a < b && length2 > max_edge * max_edge) queue.emplace(length2, a, b, t, k);
      }
    };
    for (int t = 0; t < int(tri.size()); ++t) offer(t);
    while (!queue.empty()) {
      const auto [length2, a, b, t, k] = queue.top();
      queue.pop();
      if (tri[t][k] != a || tri[t][(k + 1) % 3] != b || nbr[t][k] < 0) continue;
      QLOSS_CHECK(p.size() < max_points, "triangulate_profile: refinement passed ", max_points, " points");
      p.push_back(0.5 * (p[a] + p[b]));
      touched.clear();
      split(t, k, int(p.size()) - 1);
      legalize();
      for (const int s : touched) offer(s);
    }
  }
};

}  // namespace

void triangulate_profile(const std::vector<Polyline2>& loops, double max_edge, MatrixX2d& P, MatrixX3i& T) {
  QLOSS_CHECK(!loops.empty(), "triangulate_profile: expected an outline, found no loops");
  QLOSS_CHECK(max_edge > 0, "triangulate_profile: expected a positive max_edge, found ", max_edge);
  Triangulation m;
  std::vector<std::vector<int>> indices;  // loop l's points, as indices into m.p
  double area = 0;
  for (size_t l = 0; l < loops.size(); ++l) {
    const double a = loop_area(loops[l]);
    QLOSS_CHECK(loops[l].size() >= 3 && (l == 0 ? a > 0 : a < 0), "triangulate_profile: loop ", l,
                " should be ", l == 0 ? "counter-clockwise" : "clockwise", " with at least 3 points (area ",
                a, ", ", loops[l].size(), " points)");
    area += a;
    indices.emplace_back(loops[l].size());
    std::iota(indices.back().begin(), indices.back().end(), int(m.p.size()));
    m.p.insert(m.p.end(), loops[l].begin(), loops[l].end());
  }
  const size_t boundary = m.p.size();
  m.tri = clip_ears(m.p, bridge_holes(m.p, indices));
  m.nbr.assign(m.tri.size(), Tri{-1, -1, -1});

  // Neighbours through a map of directed edges -> 3 t + k.
  std::map<std::pair<int, int>, int> edges;
  for (int t = 0; t < int(m.tri.size()); ++t)
    for (int k = 0; k < 3; ++k) edges[{m.tri[t][k], m.tri[t][(k + 1) % 3]}] = 3 * t + k;
  QLOSS_CHECK(edges.size() == 3 * m.tri.size(), "triangulate_profile: ear clipping repeated an edge");
  for (const auto& [e, s] : edges) {
    const auto twin = edges.find({e.second, e.first});
    if (twin != edges.end()) m.nbr[s / 3][s % 3] = twin->second / 3;
  }

  for (int t = 0; t < int(m.tri.size()); ++t)
    for (int k = 0; k < 3; ++k) m.pending.emplace_back(t, k);
  m.legalize();
  m.refine(max_edge, boundary * 4 + size_t(20.0 * area / (max_edge * max_edge)) + 100);

  P.resize(Eigen::Index(m.p.size()), 2);
  for (size_t i = 0; i < m.p.size(); ++i) P.row(Eigen::Index(i)) = m.p[i].transpose();
  T.resize(Eigen::Index(m.tri.size()), 3);
  for (size_t t = 0; t < m.tri.size(); ++t) T.row(Eigen::Index(t)) << m.tri[t][0], m.tri[t][1], m.tri[t][2];
}

}  // namespace qloss
