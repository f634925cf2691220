#pragma once
// Anchored inverse scaling point: the inverse scaling point written relative to the camera
// centre it was first seen from, x = [r0 | X' Y' Z' | w], Euclidean point r0 + [X' Y' Z'] / w
// (Sola et al. call this form the anchored homogeneous point, IJCV 2012).
//
// Why it exists: the world-frame inverse scaling point is X'_w = X' + w r0, and writing it
// down at initialisation freezes the product w r0 at the prior mean of w. The filter then
// believes the point moves with the camera's position error at that instant by the factor
// w_prior / w instead of 1, a correlation error that grows with the camera's position
// uncertainty and makes the filter inconsistent (measured in docs/results.md). Keeping r0 in
// the state relinearises that product at every update. Once the depth is known well
// (Civera's linearity index, anchoredLinearityIndex), the feature is converted to the
// 4-parameter world form (anchoredToInverseScaling), as inverse depth points are converted
// to XYZ. Derivations in docs/landmarks.md, section 5.

#include "slam/landmarks/landmark_model.hpp"

namespace slam {

class AnchoredInverseScalingModel final : public LandmarkModel {
 public:
  LandmarkKind kind() const override { return LandmarkKind::AnchoredInverseScaling; }
  int size() const override { return 7; }

  /// r0 = r_wc, X' = R(qn) d, w = prior.inverse_depth_mean; noise (u, v, w) with covariance
  /// diag(sigma_px^2, sigma_px^2, prior.inverse_depth_sigma^2). d = backProject(uv) has z = 1.
  /// Every component is linear in what it is made of: no product is frozen.
  LandmarkInit initialize(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Vector2d& uv,
                          double sigma_px, const LandmarkPrior& prior) const override;

  /// uv = project(h_c), h_c = R(q)^T ([X' Y' Z'] + w (r0 - r_wc)); defined for every w.
  /// depth = sign(w) h_c.z (sign(0) = +1).
  bool predict(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Ref<const Eigen::VectorXd>& x,
               LandmarkPrediction* out) const override;

  /// p_w = r0 + [X' Y' Z'] / w, J_p_x = [I, I / w, -[X' Y' Z'] / w^2]. False when
  /// |w| <= kInverseScalingFiniteRatio * |[X' Y' Z']| or x is not finite.
  bool toEuclidean(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Vector3d* p_w,
                   Eigen::MatrixXd* J_p_x = nullptr) const override;
};

/// The world-frame inverse scaling point of anchored x: [X' + w r0 ; w], and its Jacobian
/// (4 x 7) [[w I, I, r0], [0, 0, 1]]. The conversion is bilinear in (w, r0); what the EKF
/// drops by linearising it is the second-order term dw dr0.
Eigen::Vector4d anchoredToInverseScaling(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         Eigen::Matrix<double, 4, 7>* J = nullptr);

/// How much converting x (covariance P, 7 x 7) to the world form would leave out, against
/// the feature's own uncertainty in the image: sqrt of the largest eigenvalue of
/// S_f^-1 C, where S_f = J P J^T is the 2 x 2 covariance of the feature's predicted pixel
/// (J = d uv / d x, 2 x 7, from predict at the current camera) and C = J_X E J_X^T the
/// image covariance of the dropped term dw dr0, E = sigma_w^2 P_r0 + P_r0w P_r0w^T (its
/// covariance for Gaussian errors), J_X the columns of J for X'. Infinite when S_f is not
/// positive definite.
/// Civera's linearity index of anchored x seen from the camera centre r_wc, with sigma_w the
/// standard deviation of w: the point is r0 + m / rho with m = X' / |X'| and rho = w / |X'|,
/// the inverse depth point of the same geometry, so the index is
/// inverseDepthLinearityIndex's, 4 sigma_d / d1 |cos alpha| with sigma_d = sigma_rho / rho^2.
/// Below MonoSlamOptions::linearity_threshold the feature is converted to the world form
/// (as inverse depth is converted to XYZ): its depth is then known well enough that
/// freezing w r0 is harmless. Infinite when w = 0 or the point is at the camera centre.
double anchoredLinearityIndex(const Eigen::Ref<const Eigen::VectorXd>& x, double sigma_w,
                              const Eigen::Vector3d& r_wc);

}  // namespace slam
