#include "slam/planar/planar_observability.hpp"

#include <Eigen/SVD>
#include <algorithm>

namespace slam {

PlanarObservabilityWindow::PlanarObservabilityWindow(const std::vector<int>& landmark_ids) : ids_(landmark_ids) {}

void PlanarObservabilityWindow::addMeasurements(const std::vector<PlanarMeasurementJacobian>& H) {
  const int n = 3 + 2 * static_cast<int>(ids_.size());
  for (const PlanarMeasurementJacobian& m : H) {
    const auto it = std::find(ids_.begin(), ids_.end(), m.landmark);
    if (it == ids_.end()) continue;
    const int col = 3 + 2 * static_cast<int>(it - ids_.begin());
    // World-frame landmarks do not move (their block of Phi's product stays the identity);
    // robocentric ones carry theirs.
    Eigen::MatrixXd row = Eigen::MatrixXd::Zero(2, n);
    row.leftCols<3>() = m.H_R * Phi_prod_;
    row.middleCols<2>(col) = m.H_L * Phi_landmark_prod_;
    blocks_.push_back(std::move(row));
  }
}

void PlanarObservabilityWindow::addPropagation(const Mat3& Phi_R) { Phi_prod_ = Phi_R * Phi_prod_; }

void PlanarObservabilityWindow::addPropagation(const Mat3& Phi_W, const Mat2& Phi_L) {
  Phi_prod_ = Phi_W * Phi_prod_;
  Phi_landmark_prod_ = Phi_L * Phi_landmark_prod_;
}

PlanarObservabilityReport PlanarObservabilityWindow::report(double relative_tolerance) const {
  PlanarObservabilityReport r;
  r.columns = 3 + 2 * static_cast<int>(ids_.size());
  r.rows = 2 * static_cast<int>(blocks_.size());
  Eigen::MatrixXd O(r.rows, r.columns);
  for (std::size_t i = 0; i < blocks_.size(); ++i) O.middleRows(2 * static_cast<int>(i), 2) = blocks_[i];
  if (r.rows == 0) {
    r.singular_values = Eigen::VectorXd::Zero(r.columns);
    r.unobservable_directions = r.columns;
    return r;
  }
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(O);
  r.singular_values = Eigen::VectorXd::Zero(r.columns);
  r.singular_values.head(svd.singularValues().size()) = svd.singularValues();
  const double threshold = relative_tolerance * r.singular_values(0);
  for (int i = 0; i < r.columns; ++i)
    if (r.singular_values(i) <= threshold) ++r.unobservable_directions;
  return r;
}

}  // namespace slam
