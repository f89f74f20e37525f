// geometry_blob.h: geometry as the JSON values the report's viewer (viewer.js) decodes.
//
// Positions P (#P by 3 double) become {"n": #P, "lo": [x, y, z], "hi": [x, y, z], "q": base64}:
// each coordinate quantised to 16 bits over its axis's range [lo, hi] (q = round(65535 (x - lo) /
// (hi - lo)), little-endian uint16, x y z per point), so a unit-sphere shape keeps about 3e-5 of
// the diameter, far below a pixel. Triangles F (#F by 3 int) become {"n": #F, "q": base64} of
// little-endian uint32 vertex indices; small integer labels (patch ids, 0 / 1 flags, each < 256)
// become {"n": count, "q": base64} of uint8. viewer.js's positions(), triangles() and bytes() read them back.
#pragma once
#include <vector>

#include "core/io/json.h"
#include "geometry/mesh.h"

namespace qloss {

Json positions_blob(const MatrixX3d& P);
Json triangles_blob(const MatrixX3i& F);
Json labels_blob(const std::vector<int>& labels);  // each in [0, 255]

// What positions_blob keeps of P: the dequantised coordinates viewer.js computes (for tests).
MatrixX3d dequantised(const Json& blob);

}  // namespace qloss
