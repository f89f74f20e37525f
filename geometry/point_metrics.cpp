// point_metrics.cpp: F-score and normal consistency by nearest neighbours (see point_metrics.h).
#include "geometry/point_metrics.h"

#include <cmath>

#include "core/error.h"
#include "geometry/kd_tree.h"

namespace qloss {
namespace {

// Fraction of the points of `from` closer than threshold to some point of `to`.
double fraction_within(const MatrixX3d& from, const MatrixX3d& to, double threshold) {
  Eigen::VectorXi I;
  Eigen::VectorXd sq;
  KdTree(to).nearest(from, I, sq);
  return double((sq.array() < threshold * threshold).count()) / double(from.rows());
}

// Mean |cos| between each normal of `from` and that of its nearest point in `to`.
double mean_abs_cosine(const MatrixX3d& from, const MatrixX3d& n_from, const MatrixX3d& to, const MatrixX3d& n_to) {
  Eigen::VectorXi I;
  Eigen::VectorXd sq;
  KdTree(to).nearest(from, I, sq);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) {
    const double lengths = n_from.row(i).norm() * n_to.row(I(i)).norm();
    if (lengths > 0.0) sum += std::abs(n_from.row(i).dot(n_to.row(I(i)))) / lengths;
  }
  return sum / double(from.rows());
}

}  // namespace

FScore f_score(const MatrixX3d& P, const MatrixX3d& Q, double threshold) {
  QLOSS_CHECK(P.rows() > 0 && Q.rows() > 0, "f_score: expected two non-empty point sets, got ", P.rows(), " and ",
              Q.rows(), " points");
  QLOSS_CHECK(threshold > 0.0, "f_score: expected a threshold > 0, got ", threshold);
  FScore s;
  s.precision = fraction_within(P, Q, threshold);
  s.recall = fraction_within(Q, P, threshold);
  if (s.precision + s.recall > 0.0) s.f = 2.0 * s.precision * s.recall / (s.precision + s.recall);
  return s;
}

double normal_consistency(const MatrixX3d& P, const MatrixX3d& NP, const MatrixX3d& Q, const MatrixX3d& NQ) {
  QLOSS_CHECK(P.rows() > 0 && Q.rows() > 0, "normal_consistency: expected two non-empty point sets");
  QLOSS_CHECK(NP.rows() == P.rows() && NQ.rows() == Q.rows(), "normal_consistency: expected one normal per point, got ",
              NP.rows(), " for ", P.rows(), " and ", NQ.rows(), " for ", Q.rows());
  return 0.5 * (mean_abs_cosine(P, NP, Q, NQ) + mean_abs_cosine(Q, NQ, P, NP));
}

}  // namespace qloss
