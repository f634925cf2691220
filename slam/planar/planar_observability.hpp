#pragma once
// Observability of the linearised planar EKF-SLAM system as a filter actually linearised it:
// the stacked matrix O = [H_k0 ; H_k0+1 Phi_k0 ; H_k0+2 Phi_k0+1 Phi_k0 ; ...] over a window of
// steps, built from the Jacobians the filter recorded (PlanarEkfSlam::lastPropagationJacobian,
// lastMeasurementJacobians), and the dimension of its null space by SVD. The true nonlinear
// system has 3 unobservable directions (global translation and rotation); Huang, Mourikis and
// Roumeliotis (IJRR 2010, section 4) show that the standard EKF's linearisation has only 2.

#include <Eigen/Core>
#include <vector>

#include "slam/planar/planar_ekf_slam.hpp"

namespace slam {

struct PlanarObservabilityReport {
  int rows = 0;                      ///< measurement rows stacked
  int columns = 0;                   ///< 3 + 2 x landmarks
  Eigen::VectorXd singular_values;   ///< of O, decreasing
  /// Singular values at or below tolerance x the largest: the numerical null-space dimension.
  int unobservable_directions = 0;
};

/// Accumulates O over a window for a fixed set of landmarks (columns [x_R, then 2 per landmark
/// in the given order]); measurements of other landmarks are left out. The first 3 columns are
/// the world-frame robot pose x_R (EKF-SLAM: landmarks do not move, Phi's landmark blocks are
/// the identity), or, for the robocentric filter, the world frame seen from the robot x_W^R
/// (every element moves: Phi is block diagonal, one block per element).
class PlanarObservabilityWindow {
 public:
  explicit PlanarObservabilityWindow(const std::vector<int>& landmark_ids);
  /// The update Jacobians of the current step (call before the step's addPropagation).
  void addMeasurements(const std::vector<PlanarMeasurementJacobian>& H);
  /// The robot block of Phi from the current step to the next (landmarks: identity).
  void addPropagation(const Mat3& Phi_R);
  /// The robocentric filter's transition: Phi_W of x_W^R and Phi_L, the 2 x 2 block every
  /// landmark shares.
  void addPropagation(const Mat3& Phi_W, const Mat2& Phi_L);
  /// Singular values and null-space dimension. Relative tolerance: the default 1e-9 sits
  /// between rounding (the exact null directions of FEJ, OC and the ideal EKF measure
  /// <= 1.1e-16 relative over a loop of Huang's circles) and the direction the standard EKF
  /// makes spuriously observable (9.4e-5 relative there; docs/planar-slam.md, section 5).
  PlanarObservabilityReport report(double relative_tolerance = 1e-9) const;

 private:
  std::vector<int> ids_;
  std::vector<Eigen::MatrixXd> blocks_;  // stacked rows, each 2 x columns
  Mat3 Phi_prod_ = Mat3::Identity();     // Phi_{k-1} ... Phi_k0 (robot block)
  Mat2 Phi_landmark_prod_ = Mat2::Identity();  // the landmarks' block (identity unless robocentric)
};

}  // namespace slam
