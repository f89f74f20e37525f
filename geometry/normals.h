// normals.h: face and vertex normals.
//
// The vertex normal is area-weighted: the sum of the (unnormalised) cross products of the
// incident faces, whose lengths are twice the face areas, then normalised (libigl's
// PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA). Faces follow the right-hand rule: (v1-v0)×(v2-v0).
#pragma once
#include "geometry/mesh.h"

namespace qloss {

// Returns #F by 3 unit face normals; a zero row for a face of zero area.
MatrixX3d face_normals(const MatrixX3d& V, const MatrixX3i& F);

// Returns #V by 3 unit vertex normals; a zero row for a vertex in no face (or whose incident
// cross products cancel).
MatrixX3d per_vertex_normals(const MatrixX3d& V, const MatrixX3i& F);

}  // namespace qloss
