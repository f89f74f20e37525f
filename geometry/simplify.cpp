// simplify.cpp: greedy quadric edge collapse with a lazy-deletion heap (see simplify.h).
//
// The heap holds candidates (priority, u, v) with the stamps that u and v had when the candidate
// was computed; a popped candidate whose stamps are out of date is stale and dropped (lazy
// deletion), and equal priorities pop in increasing (u, v), so the order is fully deterministic.
// Every candidate is pushed with a placement that passed the geometric check at push time; an
// edge with no such placement, or whose collapse breaks the link condition when popped, is
// "blocked" at both ends, and pushed again when a later collapse changes the faces around one of
// them. So the heap runs empty only when no allowed collapse is left; the checks are then
// relaxed (see simplify()).
#include "geometry/simplify.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "geometry/collapse_mesh.h"
#include "geometry/quadrics.h"

namespace qloss {

namespace {

using Quadric = Eigen::Matrix4d;

// 24 bytes: the heap holds about 1.5 of them per input triangle. The placement is kept as its
// index into placements(), recomputed when the candidate is popped: a candidate that is not stale
// has the quadrics and positions of u and v it was pushed with, so the recomputed point has the
// same bits. A stamp counts the collapses of its vertex, so it stays below the vertex count,
// which simplify() checks is below 2^30.
struct Candidate {
  double priority;  // the quadric cost, penalised for badly shaped faces (see Collapser::push)
  int u, v;         // u < v; v collapses into u
  uint32_t stamp_u;
  uint32_t stamp_v : 30;
  uint32_t placement : 2;  // index into placements(Q[u] + Q[v], V[u], V[v], min_rcond)
};
constexpr uint32_t kMaxStamp = (uint32_t(1) << 30) - 1;

// Orders the heap so that the smallest (priority, u, v) is on top; the stamps and the placement
// make it a total order, so which of two candidates pops first never depends on the heap's layout.
struct Later {
  bool operator()(const Candidate& a, const Candidate& b) const {
    return std::make_tuple(a.priority, a.u, a.v, a.stamp_u, uint32_t(a.stamp_v), uint32_t(a.placement)) >
           std::make_tuple(b.priority, b.u, b.v, b.stamp_u, uint32_t(b.stamp_v), uint32_t(b.placement));
  }
};

// A binary heap in a vector (std::push_heap / pop_heap, as std::priority_queue). When the vector
// is full, the stale candidates are dropped before it may grow, and it grows by a quarter only
// when they were fewer than a quarter: a popped stale candidate is dropped anyway, and Later is a
// total order, so what pops is the same. Without this the stale candidates of a big mesh
// outnumber the live ones (the vector grew to 4 million for 1.5 million edges).
struct Heap {
  std::vector<Candidate> items;

  bool empty() const { return items.empty(); }
  const Candidate& top() const { return items.front(); }
  void pop() {
    std::pop_heap(items.begin(), items.end(), Later{});
    items.pop_back();
  }
  template <class Stale>
  void push(const Candidate& c, const Stale& stale) {
    if (items.size() == items.capacity() && !items.empty()) {
      std::erase_if(items, stale);
      std::make_heap(items.begin(), items.end(), Later{});
      if (4 * items.size() > 3 * items.capacity()) items.reserve(items.capacity() + items.capacity() / 4);
    }
    items.push_back(c);
    std::push_heap(items.begin(), items.end(), Later{});
  }
};

double quadric_cost(const Quadric& Q, const Eigen::Vector3d& p) {
  const Eigen::Vector4d x(p.x(), p.y(), p.z(), 1.0);
  return std::max(0.0, x.dot(Q * x));
}

// Sum over faces of area · p pᵀ, plus boundary_weight · |e|² · p pᵀ for the plane through each
// boundary edge e perpendicular to its face (QSlim's discontinuity constraint). Area weighting
// (QSlim's default) rather than vertex_quadrics' unweighted sum: unweighted quadrics gave 1-52%
// lower Hausdorff errors on 9 of the ABC meshes but cut the rounded ends off abc5's thin plates
// (49 times higher there, 1.3 times MeshLab's).
std::vector<Quadric> initial_quadrics(const CollapseMesh& M, double boundary_weight) {
  const MatrixX4d P = face_planes(M.V, M.F);
  std::vector<Quadric> Q(M.V.rows(), Quadric::Zero());
  for (int f = 0; f < static_cast<int>(M.F.rows()); ++f) {
    const Eigen::Vector3d v0 = M.V.row(M.F(f, 0)), v1 = M.V.row(M.F(f, 1)), v2 = M.V.row(M.F(f, 2));
    const double area = 0.5 * (v1 - v0).cross(v2 - v0).norm();
    const Eigen::Vector4d p = P.row(f).transpose();
    const Quadric Qf = area * p * p.transpose();
    for (int k = 0; k < 3; ++k) Q[M.F(f, k)] += Qf;
    for (int k = 0; k < 3; ++k) {
      const int a = M.F(f, k), b = M.F(f, (k + 1) % 3);
      int faces_of_edge = 0;
      for (int g : M.VF[a]) faces_of_edge += M.F(g, 0) == b || M.F(g, 1) == b || M.F(g, 2) == b;
      if (faces_of_edge != 1) continue;
      const Eigen::Vector3d e = M.V.row(b) - M.V.row(a);
      const Eigen::Vector3d n = e.cross(p.head<3>());
      if (!(n.norm() > 0.0)) continue;  // zero-length edge or zero-area face: no plane
      const Eigen::Vector3d unit = n.normalized();
      const Eigen::Vector4d c(unit.x(), unit.y(), unit.z(), -unit.dot(M.V.row(a)));
      const Quadric Qe = boundary_weight * e.squaredNorm() * c * c.transpose();
      Q[a] += Qe;
      Q[b] += Qe;
    }
  }
  return Q;
}

// Where the collapse of edge (a, b) may put the merged vertex: a, b, their midpoint and, when
// the 3x3 block A of Q is well-conditioned, -A⁻¹b, the minimiser of Q.
std::vector<Eigen::Vector3d> placements(const Quadric& Q, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, double min_rcond) {
  std::vector<Eigen::Vector3d> P = {a, b, 0.5 * (a + b)};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(Q.topLeftCorner<3, 3>());
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  if (lambda(2) > 0.0 && lambda(0) > min_rcond * lambda(2)) {
    const Eigen::Matrix3d& U = eig.eigenvectors();
    P.push_back(-U *
                ((U.transpose() * Q.topRightCorner<3, 1>()).array() / lambda.array()).matrix());
  }
  return P;
}

bool is_stale(const CollapseMesh& M, const Candidate& c) {
  return !M.vertex_alive[c.u] || !M.vertex_alive[c.v] || M.stamp[c.u] != c.stamp_u ||
         M.stamp[c.v] != c.stamp_v;
}

// The state of one simplification: the mesh, its quadrics, the heap and the checks in force.
struct Collapser {
  CollapseMesh M;
  std::vector<Quadric> Q;  // #V quadrics, Q[u] += Q[v] on each collapse
  // #V: per vertex, the other ends of its edges that had no allowed collapse when last tried.
  std::vector<std::vector<int>> blocked;
  Heap heap;
  double min_cos = 0.0;  // cos of the largest normal turn allowed
  double min_rcond = 0.0;
  double quality_threshold = 0.0;
  double cost_floor = 0.0;      // costs below this are rounding noise (flat regions)

  // Pushes the edge (a, b) with its best allowed placement, or blocks both ends when no
  // placement is allowed now. As in VCG (MeshLab), the priority of a placement is its quadric
  // cost (at least cost_floor) multiplied by max(1, quality_threshold / q), q the worst quality
  // of the faces it leaves: among equally cheap collapses (a flat region) the one that leaves
  // the best-shaped triangles goes first, instead of fans growing around one vertex. Placements
  // are tried cheapest first, and those that cost more than the best priority so far are
  // skipped (the penalty only raises a priority); ties keep the order of placements().
  void push(int a, int b) {
    const int u = std::min(a, b), v = std::max(a, b);
    if (M.frozen[u] || M.frozen[v]) return;  // never collapses: not worth blocking
    const Quadric Quv = Q[u] + Q[v];
    const std::vector<Eigen::Vector3d> P = placements_of(u, v, Quv);
    std::vector<std::pair<double, int>> order;  // (cost, index into P)
    for (int i = 0; i < static_cast<int>(P.size()); ++i)
      order.push_back({std::max(cost_floor, quadric_cost(Quv, P[i])), i});
    std::sort(order.begin(), order.end());
    Candidate best{std::numeric_limits<double>::infinity(), u, v, M.stamp[u], M.stamp[v], 0};
    for (const auto& [cost, i] : order) {
      if (cost >= best.priority) break;
      const double quality = collapse_quality(M, u, v, P[i], min_cos);
      if (quality < 0.0) continue;
      const double priority =
          quality < quality_threshold ? cost * (quality_threshold / quality) : cost;
      if (priority < best.priority) {
        best.priority = priority;
        best.placement = uint8_t(i);
      }
    }
    if (best.priority < std::numeric_limits<double>::infinity())
      heap.push(best, [&](const Candidate& c) { return is_stale(M, c); });
    else
      block(u, v);
  }

  std::vector<Eigen::Vector3d> placements_of(int u, int v, const Quadric& Quv) const {
    return placements(Quv, M.V.row(u).transpose(), M.V.row(v).transpose(), min_rcond);
  }

  void block(int u, int v) {
    blocked[u].push_back(v);
    blocked[v].push_back(u);
  }

  void push_all() {
    size_t edges = 0;  // room for every edge and a quarter more: the first collapses need not grow it
    for (int u = 0; u < static_cast<int>(M.V.rows()); ++u)
      for (int w : vertex_neighbors(M, u)) edges += u < w;
    heap.items.reserve(edges + edges / 4);
    for (int u = 0; u < static_cast<int>(M.V.rows()); ++u)
      for (int w : vertex_neighbors(M, u))
        if (u < w) push(u, w);
  }

  // Pops candidates until one collapses; false when the heap runs empty first.
  bool collapse_cheapest() {
    while (!heap.empty()) {
      const Candidate c = heap.top();
      heap.pop();
      if (is_stale(M, c)) continue;
      if (!link_condition(M, c.u, c.v)) {
        block(c.u, c.v);
        continue;
      }
      const Eigen::Vector3d p = placements_of(c.u, c.v, Q[c.u] + Q[c.v])[c.placement];
      if (collapse_quality(M, c.u, c.v, p, min_cos) < 0.0) {  // a neighbour moved since
        push(c.u, c.v);
        continue;
      }
      collapse_edge(c.u, c.v, p, M);
      Q[c.u] += Q[c.v];
      blocked[c.u].clear();  // all its edges are pushed again just below
      blocked[c.v].clear();
      for (int w : vertex_neighbors(M, c.u)) {
        push(c.u, w);
        // The faces around w changed, so its blocked edges may be allowed now. An edge (w, x)
        // is still an edge while x is alive: only a collapse involving w or x removes it.
        std::vector<int> others = std::move(blocked[w]);
        blocked[w].clear();
        std::sort(others.begin(), others.end());
        others.erase(std::unique(others.begin(), others.end()), others.end());
        for (int x : others)
          if (x != c.u && M.vertex_alive[x]) push(w, x);
      }
      return true;
    }
    return false;
  }
};

}  // namespace

void simplify(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
              MatrixX3i& Fout, const SimplifyOptions& options) {
  QLOSS_CHECK(target_vertices >= 3, "simplify: target_vertices is ", target_vertices,
              ", expected at least 3");
  QLOSS_CHECK(options.max_normal_angle > 0.0 && options.max_normal_angle <= 180.0,
              "simplify: max_normal_angle is ", options.max_normal_angle,
              ", expected (0, 180] degrees");
  QLOSS_CHECK(V.rows() <= kMaxStamp, "simplify: the mesh has ", V.rows(), " vertices, more than ", kMaxStamp);
  Collapser C;
  collapse_mesh(V, F, C.M);
  QLOSS_CHECK(C.M.live_vertices >= target_vertices, "simplify: the mesh has ", C.M.live_vertices,
              " vertices, fewer than the target ", target_vertices,
              " (refine it first: resample_to_count.h)");
  C.Q = initial_quadrics(C.M, options.boundary_weight);
  C.min_rcond = options.min_rcond;
  C.quality_threshold = options.quality_threshold;
  // Area-weighted costs scale as length⁴; the floor is relative to the bounding box diagonal.
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  C.cost_floor = 1e-15 * std::pow(diagonal, 4);
  // When no allowed collapse is left, the normal check is relaxed in steps (a larger turn is
  // allowed, then any turn that leaves the face non-degenerate); the link condition never is.
  const double first = options.max_normal_angle;
  const std::vector<double> angles = {first, 0.5 * (first + 180.0), 180.0};
  for (size_t level = 0; C.M.live_vertices > target_vertices; ++level) {
    QLOSS_CHECK(level < angles.size(), "simplify: stuck at ", C.M.live_vertices,
                " vertices above the target ", target_vertices,
                ": every remaining collapse would change the topology");
    C.min_cos = std::cos(angles[level] * std::numbers::pi / 180.0);
    C.heap = Heap();
    C.blocked.assign(C.M.V.rows(), {});
    C.push_all();
    while (C.M.live_vertices > target_vertices && C.collapse_cheapest()) {
    }
  }
  live_mesh(C.M, Vout, Fout);
}

}  // namespace qloss
