// resample_to_count.cpp: refine, then simplify to the exact count (see resample_to_count.h).
#include "geometry/resample_to_count.h"

#include "geometry/refine.h"

namespace qloss {

void resample_to_count(const MatrixX3d& V, const MatrixX3i& F, int target_vertices, MatrixX3d& Vout,
                       MatrixX3i& Fout, const SimplifyOptions& options) {
  if (refine_splits(V, F, target_vertices) == 0)  // enough vertices: no refined copy of a big mesh
    return simplify(V, F, target_vertices, Vout, Fout, options);
  MatrixX3d Vr;
  MatrixX3i Fr;
  refine(V, F, target_vertices, Vr, Fr);
  simplify(Vr, Fr, target_vertices, Vout, Fout, options);
}

}  // namespace qloss
