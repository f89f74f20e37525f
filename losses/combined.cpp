// combined.cpp: the weighted sum of the loss terms.
#include "losses/combined.h"

#include "core/error.h"
#include "core/ops.h"
#include "losses/chamfer.h"
#include "losses/compare/l1.h"
#include "losses/compare/normal.h"
#include "losses/quadric.h"
#include "losses/compare/surface.h"

namespace qloss {

LossValues combined_loss(const Tensor& Y, const LossTargets& targets, const LossWeights& w, Reduction reduction,
                         std::optional<Reduction> l1_reduction) {
  const Tensor& X = targets.points;
  ChamferResult cd = chamfer(X, Y, reduction);
  LossValues out;
  Tensor total;
  auto add_term = [&](const char* name, double weight, const Tensor& value) {
    out.terms.push_back({name, value.item()});
    Tensor weighted = mul_scalar(value, float(weight));
    total = total.defined() ? add(total, weighted) : weighted;
  };
  if (w.chamfer != 0.0) add_term("chamfer", w.chamfer, cd.loss);
  if (w.quadric != 0.0 || w.surface != 0.0 || w.normal != 0.0 || w.l1 != 0.0) {
    const Tensor S = matched_points(Y, cd.x_to_y);  // s_t for every input vertex t
    if (w.quadric != 0.0) add_term("quadric", w.quadric, quadric_loss(S, targets.quadrics, reduction));
    if (w.surface != 0.0) add_term("surface", w.surface, surface_loss(S, X, targets.meshes, reduction));
    if (w.normal != 0.0) add_term("normal", w.normal, normal_loss(S, X, targets.normals, targets.meshes, reduction));
    if (w.l1 != 0.0) add_term("l1", w.l1, l1_loss(S, X, l1_reduction.value_or(reduction)));
  }
  out.total = total;
  return out;
}

}  // namespace qloss
