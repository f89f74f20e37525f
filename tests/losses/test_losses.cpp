// test_losses.cpp: the gradcheck table of every loss (and of every op of losses/), Chamfer against brute force, the properties the
// paper's losses must have, and bad input.
#include <doctest/doctest.h>

#include <limits>
#include <optional>

#include "core/error.h"
#include "core/ops.h"
#include "geometry/adjacency.h"
#include "geometry/point_triangle.h"
#include "geometry/quadrics.h"
#include "losses/chamfer.h"
#include "losses/combined.h"
#include "losses/compare/l1.h"
#include "losses/compare/normal.h"
#include "losses/quadric.h"
#include "losses/compare/surface.h"
#include "tests/core/gradcheck.h"

namespace qloss::test {

// A small closed mesh: an octahedron scaled by `r`, its targets (points, quadrics, normals, topology).
struct Octahedron {
  MatrixX3d V;
  MatrixX3i F;
  LossTargets targets;

  explicit Octahedron(int B = 1) {
    V.resize(6, 3);
    V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
    F.resize(8, 3);
    F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
    const MatrixX16d Q = vertex_quadrics(V, F);
    std::vector<float> pts, qs, ns;
    for (int b = 0; b < B; ++b)
      for (int t = 0; t < 6; ++t) {
        for (int k = 0; k < 3; ++k) pts.push_back(float(V(t, k))), ns.push_back(float(V(t, k)));
        for (int k = 0; k < 16; ++k) qs.push_back(float(Q(t, k)));
      }
    targets.points = Tensor::from({B, 6, 3}, pts);
    targets.quadrics = Tensor::from({B, 6, 16}, qs);
    targets.normals = Tensor::from({B, 6, 3}, ns);
    targets.meshes.assign(size_t(B), mesh_topology(F, 6));
  }
};

// Random points in [-1, 1]³ (no two closer than a tie could make trouble, with high probability).
static Tensor random_points(int64_t B, int64_t N, uint64_t seed, bool grad = false) {
  Rng rng(seed, 0);
  std::vector<float> v(size_t(B * N * 3));
  for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
  return Tensor::from({B, N, 3}, v, grad);
}

// Chamfer by definition: every pair, in double.
static double brute_chamfer(const Tensor& X, const Tensor& Y, Reduction r) {
  const int64_t B = X.size(0), N = X.size(1), M = Y.size(1);
  double total = 0.0;
  for (int64_t b = 0; b < B; ++b) {
    auto side = [&](const Tensor& P, int64_t n, const Tensor& Q, int64_t m) {
      double acc = 0.0;
      for (int64_t i = 0; i < n; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (int64_t j = 0; j < m; ++j) {
          double d = 0.0;
          for (int k = 0; k < 3; ++k) {
            const double diff = double(P.data()[(b * n + i) * 3 + k]) - Q.data()[(b * m + j) * 3 + k];
            d += diff * diff;
          }
          best = std::min(best, d);
        }
        acc += best;
      }
      return r == Reduction::Mean ? acc / double(n * B) : acc / double(B);
    };
    total += side(X, N, Y, M) + side(Y, M, X, N);
  }
  return total;
}

TEST_CASE("chamfer: equals brute force for N != M, N = 1 and duplicate points") {
  for (Reduction r : {Reduction::PaperSum, Reduction::Mean}) {
    Tensor X = random_points(3, 37, 1), Y = random_points(3, 53, 2);
    CHECK(chamfer(X, Y, r).loss.item() == doctest::Approx(brute_chamfer(X, Y, r)).epsilon(1e-5));
    Tensor one = random_points(2, 1, 3), many = random_points(2, 20, 4);
    CHECK(chamfer(one, many, r).loss.item() == doctest::Approx(brute_chamfer(one, many, r)).epsilon(1e-5));
    std::vector<float> dup = random_points(1, 10, 5).values();
    dup.insert(dup.end(), dup.begin(), dup.end());  // every point twice
    Tensor D = Tensor::from({1, 20, 3}, dup), Z = random_points(1, 7, 6);
    ChamferResult c = chamfer(D, Z, r);
    CHECK(c.loss.item() == doctest::Approx(brute_chamfer(D, Z, r)).epsilon(1e-5));
    ChamferResult self = chamfer(Z, D, r);
    for (int64_t j = 0; j < 7; ++j) CHECK(self.x_to_y.data[size_t(j)] < 10);  // ties -> the lowest index
  }
}

TEST_CASE("chamfer: a set against itself is 0 and matches every point to itself") {
  Tensor X = random_points(2, 100, 7);
  ChamferResult c = chamfer(X, X, Reduction::PaperSum);
  CHECK(c.loss.item() == 0.0f);
  for (int64_t i = 0; i < 200; ++i) CHECK(c.x_to_y.data[size_t(i)] == i % 100);
}

// The gradcheck table of losses/: one row per check, naming the op whose graph it checks (the three
// fused errors of core/op_list.h) or none for a composition of core ops (Chamfer, L1, the sum).
struct LossRow {
  const char* name;
  std::optional<Op> op;
  OpFn f;
  uint64_t seed;
  float eps;
};

static std::vector<LossRow> loss_rows(const LossTargets& T) {
  using V = const std::vector<Tensor>&;
  const LossWeights w = LossWeights{.chamfer = 1, .quadric = 0.5, .surface = 0.3, .normal = 0.2, .l1 = 0.1};
  return {
      {"chamfer", std::nullopt, [&T](V in) { return chamfer(T.points, in[0], Reduction::PaperSum).loss; }, 1, 1e-3f},
      {"chamfer_mean", std::nullopt, [](V in) { return chamfer(in[0], random_points(2, 9, 4), Reduction::Mean).loss; }, 2,
       1e-3f},
      {"quadric", Op::quadric_error, [&T](V in) { return quadric_error(in[0], T.quadrics); }, 3, 1e-2f},
      {"surface", Op::surface_error, [&T](V in) { return surface_error(in[0], T.points, T.meshes); }, 4, 1e-3f},
      {"normal", Op::normal_error, [&T](V in) { return normal_error(in[0], T.points, T.normals, T.meshes); }, 5, 1e-3f},
      {"l1", std::nullopt, [&T](V in) { return l1_loss(in[0], T.points, Reduction::PaperSum); }, 6, 1e-3f},
      {"combined", std::nullopt, [&T, w](V in) { return combined_loss(in[0], T, w, Reduction::PaperSum).total; }, 7, 1e-3f},
  };
}

TEST_CASE("gradcheck: every loss") {
  Octahedron oct(2);
  const LossTargets& T = oct.targets;
  // Y near the octahedron's vertices, so the matched points and their gradients are well defined.
  std::vector<float> y;
  Rng rng(9, 0);
  for (int b = 0; b < 2; ++b)
    for (int t = 0; t < 6; ++t)
      for (int k = 0; k < 3; ++k)  // offsets of 0.02 to 0.15 keep |x - y| away from L1's kink
        y.push_back(T.points.data()[(b * 6 + t) * 3 + k] * 0.8f + (rng.below(2) ? 1.0f : -1.0f) * rng.uniform(0.02f, 0.15f));
  Tensor Y = Tensor::from({2, 6, 3}, y, true);
  for (const LossRow& row : loss_rows(T)) {
    SUBCASE(row.name) { gradcheck(row.f, {Y}, row.seed, row.eps, 2e-3, 1e-2, row.op); }
  }
}

TEST_CASE("gradcheck: every op of losses/ has a row") {
  Octahedron oct(1);
  std::vector<Op> covered;
  for (const LossRow& row : loss_rows(oct.targets))
    if (row.op) covered.push_back(*row.op);
  check_every_op_has_a_row(OpLayer::losses, covered);
}

TEST_CASE("quadric: 0 on the input vertices, and its gradient on a flat region is along the normal") {
  Octahedron oct;
  CHECK(std::abs(quadric_loss(oct.targets.points, oct.targets.quadrics, Reduction::PaperSum).item()) < 1e-6f);
  // A flat square of 4 triangles around vertex 4 in the plane z = 0: Q_4 = 4 n nᵀ with n = z.
  MatrixX3d V(5, 3);
  V << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0, 0, 0, 0;
  MatrixX3i F(4, 3);
  F << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  const MatrixX16d Q = vertex_quadrics(V, F);
  std::vector<float> q(Q.row(4).data(), Q.row(4).data() + 16);
  for (float& v : q) v = float(v);
  Tensor S = Tensor::from({1, 1, 3}, {0.3f, -0.2f, 0.1f}, true);
  Tensor e = quadric_error(S, Tensor::from({1, 1, 16}, std::vector<float>(q.begin(), q.end())));
  CHECK(e.item() == doctest::Approx(4 * 0.1 * 0.1));  // 4 planes, distance 0.1 to each
  e.backward(Tensor::full({1, 1}, 1.0f));
  CHECK(S.grad()[0] == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(S.grad()[1] == doctest::Approx(0.0).epsilon(1e-6));
  CHECK(S.grad()[2] == doctest::Approx(8 * 0.1));  // ∂/∂z of 4 z²
}

TEST_CASE("surface: 0 on the surface, and never more than the quadric's nearest-plane distance allows") {
  Octahedron oct;
  Tensor X = oct.targets.points;
  CHECK(surface_loss(X, X, oct.targets.meshes, Reduction::PaperSum).item() == 0.0f);
  // A point above a face's interior: its distance to the triangle is the distance to the plane,
  // and the quadric error sums that plane with the others, so surface <= quadric.
  Tensor S = random_points(1, 6, 11);
  for (int64_t i = 0; i < S.numel(); ++i) S.data()[i] = 0.9f * X.data()[i] + 0.05f * S.data()[i];
  Tensor se = surface_error(S, X, oct.targets.meshes), qe = quadric_error(S, oct.targets.quadrics);
  for (int64_t t = 0; t < 6; ++t) CHECK(se.data()[t] <= qe.data()[t] + 1e-6f);
}

TEST_CASE("losses: bad input gives clear errors") {
  Octahedron oct;
  Tensor Y = random_points(2, 6, 1);
  CHECK_THROWS_WITH(chamfer(oct.targets.points, Y, Reduction::PaperSum), doctest::Contains("batch sizes differ"));
  CHECK_THROWS_WITH(chamfer(Tensor::zeros({2, 0, 3}), Y, Reduction::PaperSum), doctest::Contains("empty point set"));
  CHECK_THROWS_WITH(chamfer(Tensor::zeros({1, 4, 2}), Y, Reduction::PaperSum), doctest::Contains("expected [B, N, 3]"));
  CHECK_THROWS_WITH(quadric_error(oct.targets.points, Tensor::zeros({1, 6, 9})),
                    doctest::Contains("Q has shape [1, 6, 9], expected [1, 6, 16]"));
  CHECK_THROWS_WITH(surface_error(oct.targets.points, oct.targets.points, {}), doctest::Contains("0 meshes for a batch of 1"));
}

// The conventions the paper's code (nitinagarwal/QuadricLoss) is compared on in losses/README.md.

TEST_CASE("chamfer: x_to_y gives each input point its nearest output point, y_to_x the reverse (N != M)") {
  const Tensor X = Tensor::from({1, 3, 3}, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  const Tensor Y = Tensor::from({1, 5, 3}, {0.9f, 0, 0, 5, 6, 7, 0, 0.1f, 0, 0, 1.2f, 0, 0.2f, 0, 0});
  const ChamferResult c = chamfer(X, Y, Reduction::PaperSum);
  CHECK(c.x_to_y.data == std::vector<int64_t>{2, 0, 3});        // N entries, indexing Y
  CHECK(c.y_to_x.data == std::vector<int64_t>{1, 2, 0, 2, 0});  // M entries, indexing X
  // s_t, what the quadric, surface, normal and L1 terms compare with input vertex t.
  CHECK(matched_points(Y, c.x_to_y).values() == std::vector<float>{0, 0.1f, 0, 0.9f, 0, 0, 0, 1.2f, 0});
}

TEST_CASE("surface: the minimum over t's real faces only (no padding triangle can be nearer)") {
  Octahedron oct;
  const Tensor X = oct.targets.points;
  // Points near the origin: an all-zero padding triangle (a point at the origin) would be nearer
  // than every real face; the paper code's padding triangle (10,12,13)-(16,17,18)-(20,21,22) is not.
  Tensor S = random_points(1, 6, 12);
  for (int64_t i = 0; i < S.numel(); ++i) S.data()[i] *= 0.1f;
  const Tensor e = surface_error(S, X, oct.targets.meshes);
  const auto faces_of = vertex_faces(oct.F, 6);
  for (int64_t t = 0; t < 6; ++t) {
    const Eigen::RowVector3d s(S.data()[t * 3], S.data()[t * 3 + 1], S.data()[t * 3 + 2]);
    double best = std::numeric_limits<double>::infinity();
    for (const int f : faces_of[size_t(t)])
      best = std::min(best, point_triangle_closest(s, oct.V.row(oct.F(f, 0)), oct.V.row(oct.F(f, 1)),
                                                   oct.V.row(oct.F(f, 2))).sq_distance);
    CHECK(e.data()[t] == doctest::Approx(best).epsilon(1e-6));
    CHECK(e.data()[t] > s.squaredNorm() + 0.1);  // what a zero triangle would have given
    const double far = point_triangle_closest(s, Eigen::RowVector3d(10, 12, 13), Eigen::RowVector3d(16, 17, 18),
                                              Eigen::RowVector3d(20, 21, 22)).sq_distance;
    CHECK(far > 100.0 * e.data()[t]);
  }
}

TEST_CASE("l1: summed over coordinates, PaperSum sums the points, Mean (--l1-reduction mean) averages them") {
  LossTargets t;
  t.points = Tensor::from({2, 2, 3}, {0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 2, 0});
  // Each point near its own vertex, so the Chamfer match is the identity: e = 0.3, 0.3 | 0.5, 0.3.
  const Tensor Y = Tensor::from({2, 2, 3}, {0.1f, 0.2f, 0, 1, 0, -0.3f, 0, 0, 0.5f, 0.1f, 2.1f, 0.1f});
  CHECK(l1_loss(Y, t.points, Reduction::PaperSum).item() == doctest::Approx((0.6 + 0.8) / 2).epsilon(1e-6));
  CHECK(l1_loss(Y, t.points, Reduction::Mean).item() == doctest::Approx((0.3 + 0.4) / 2).epsilon(1e-6));
  const LossWeights w = LossWeights{.chamfer = 1, .l1 = 1};
  const LossValues same = combined_loss(Y, t, w, Reduction::PaperSum);
  const LossValues own = combined_loss(Y, t, w, Reduction::PaperSum, Reduction::Mean);
  REQUIRE(same.terms.size() == 2);
  REQUIRE(own.terms.size() == 2);
  CHECK(same.terms[1].second == doctest::Approx(0.7).epsilon(1e-6));
  CHECK(own.terms[1].second == doctest::Approx(0.35).epsilon(1e-6));
  CHECK(own.terms[0].second == same.terms[0].second);  // the Chamfer term keeps the run's reduction
  CHECK(own.total.item() == doctest::Approx(same.terms[0].second + 0.35).epsilon(1e-6));
}

}  // namespace qloss::test
