// resample_to_count.cpp: refine, then simplify to the exact count (see resample_to_count.h).
#include "geometry/resample_to_count.h"

#include "geometry/refine.h"

namespace qloss {

void resample_to_count(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
                       MatrixX3i& Fout, const SimplifyOptions& options) {
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, target_vertices, Vr, Fr);  // a copy when F already references enough vertices
  simplify(Vr, Fr, target_vertices, Vout, Fout, options);
}

}  // namespace qloss
