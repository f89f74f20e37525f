// test_losses_parity.cpp: every loss against the paper code's formulas in PyTorch 1.13, on the real
// 2500-vertex ABC mesh (fixture losses.safetensors: B = 2, N = M = 2500; see make_fixtures.py).
// The quadric, surface, normal and L1 references are the paper's formulas evaluated in float64 on
// the fixture's float32 inputs. Tolerances: loss values rtol 2e-5 (float32 sums of 2500 terms in
// another order); gradients rtol 1e-4, atol 1e-6.
#include <doctest/doctest.h>

#include "geometry/normals.h"
#include "geometry/quadrics.h"
#include "losses/chamfer.h"
#include "losses/compare/l1.h"
#include "losses/compare/normal.h"
#include "losses/quadric.h"
#include "losses/compare/surface.h"
#include "tests/fixture.h"

namespace qloss::test {

struct LossFixture {
  Fixture fx{"losses.safetensors"};
  Tensor X = fx.tensor("losses.V"), Q = fx.tensor("losses.Q"), normals = fx.tensor("losses.normals");
  std::vector<MeshTopology> meshes;
  MatrixX3i F;

  LossFixture() {
    const Indices f = fx.indices("losses.F");
    F.resize(f.shape[0], 3);
    for (int64_t i = 0; i < f.shape.numel(); ++i) F.data()[i] = int(f.data[size_t(i)]);
    meshes.assign(2, mesh_topology(F, X.size(1)));
  }
  Tensor Y() const { return fx.tensor("losses.Y", true); }
  double value(const std::string& name) const { return fx.tensor("losses." + name).item(); }
};

TEST_CASE("parity: Chamfer, both conventions, values, correspondences and gradients") {
  LossFixture L;
  for (auto [tag, r] : {std::pair{"sum", Reduction::PaperSum}, std::pair{"mean", Reduction::Mean}}) {
    Tensor Y = L.Y();
    ChamferResult c = chamfer(L.X, Y, r);
    CHECK(c.loss.item() == doctest::Approx(L.value(std::string("chamfer_") + tag)).epsilon(2e-5));
    CHECK(c.x_to_y.data == L.fx.indices("losses.x_to_y").data);
    CHECK(c.y_to_x.data == L.fx.indices("losses.y_to_x").data);
    c.loss.backward();
    check_grad_close(Y, L.fx.tensor(std::string("losses.chamfer_") + tag + "_grad"), "chamfer grad", 1e-4, 1e-6);
  }
}

TEST_CASE("parity: quadric, surface, normal and L1 losses on the matched points") {
  LossFixture L;
  struct Term {
    const char* name;
    std::function<Tensor(const Tensor&)> f;
    double atol;
  };
  const std::vector<Term> terms = {
      {"quadric", [&](const Tensor& S) { return quadric_loss(S, L.Q, Reduction::PaperSum); }, 1e-6},
      {"surface", [&](const Tensor& S) { return surface_loss(S, L.X, L.meshes, Reduction::PaperSum); }, 1e-6},
      {"normal", [&](const Tensor& S) { return normal_loss(S, L.X, L.normals, L.meshes, Reduction::PaperSum); }, 1e-6},
      {"l1", [&](const Tensor& S) { return l1_loss(S, L.X, Reduction::PaperSum); }, 1e-6},
  };
  for (const Term& t : terms) {
    Tensor Y = L.Y();
    Tensor value = t.f(matched_points(Y, nearest_neighbours(L.X, Y)));
    CHECK_MESSAGE(value.item() == doctest::Approx(L.value(t.name)).epsilon(2e-5), t.name);
    value.backward();
    check_grad_close(Y, L.fx.tensor(std::string("losses.") + t.name + "_grad"), std::string(t.name) + " grad", 1e-4,
                     t.atol);
  }
}

TEST_CASE("parity: vertex quadrics and normals of geometry/ match the reference formulas") {
  LossFixture L;
  for (int b = 0; b < 2; ++b) {
    MatrixX3d V(L.X.size(1), 3);
    for (int64_t i = 0; i < V.size(); ++i) V.data()[i] = L.X.data()[b * V.size() + i];
    const MatrixX16d Q = vertex_quadrics(V, L.F);
    const MatrixX3d n = per_vertex_normals(V, L.F);
    std::vector<float> q(Q.data(), Q.data() + Q.size()), nn(n.data(), n.data() + n.size());
    const float* fq = L.Q.data() + b * Q.size();
    const float* fn = L.normals.data() + b * n.size();
    check_close(q.data(), Shape{int64_t(q.size())}, Tensor::from({int64_t(q.size())}, {fq, fq + q.size()}),
                "vertex quadrics", 1e-4, 1e-5);
    check_close(nn.data(), Shape{int64_t(nn.size())}, Tensor::from({int64_t(nn.size())}, {fn, fn + nn.size()}),
                "vertex normals", 1e-4, 1e-5);
  }
}

}  // namespace qloss::test
