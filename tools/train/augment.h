// augment.h: the paper code's data augmentation (utils/provider.py, utils/pc_utils.py of the
// quadric-loss repository) and the order of samples in an epoch.
//
// With augmentation each training shape appears four times per epoch: scaled, rotated, rotated and
// scaled, and as it is — drawn afresh every epoch. Scaling: one of the x or z axes, by s ~ U(0.5,
// 1.5). Rotation: about one of x, y, z, by an angle clip(0.1 N(0, 1), −0.1, 0.1) π (at most 18°).
// After either, the shape is normalised into the unit sphere again (bounding-box centre, farthest
// vertex at radius 1); its quadrics and normals are recomputed from the transformed vertices.
#pragma once
#include <vector>

#include "core/rng.h"
#include "geometry/mesh.h"

namespace qloss {

struct Variant {
  int64_t sample;       // index into the split
  bool scale, rotate;   // which transforms to draw
};

// The epoch's visiting order: every sample (x4 variants with augmentation), shuffled with rng.
std::vector<Variant> epoch_order(int64_t samples, bool augment, Rng rng);

// V transformed as `v` asks (transforms drawn from rng) and normalised into the unit sphere.
MatrixX3d augment_vertices(const MatrixX3d& V, const Variant& v, Rng& rng);

}  // namespace qloss
