#pragma once
// The interface every map-feature parametrization implements (inverse scaling, inverse
// depth, XYZ): undelayed initialisation from one pixel with its prior, measurement
// prediction with Jacobians, and conversion to a Euclidean point. The EKF sees a
// landmark only through this interface, so the parametrizations can be compared in the
// same filter. Derivations in docs/landmarks.md.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/quaternion.hpp"

namespace slam {

/// Camera pose as the 13-state camera stores it: position of the camera centre in the world
/// and the Hamilton quaternion (w, x, y, z) of R_wc (camera to world). The quaternion is a
/// filter state and may be slightly off unit length; models use quatToRotation (which
/// returns |q|^2 R) consistently with their Jacobians.
struct CameraPoseQ {
  Eigen::Vector3d r_wc{0, 0, 0};
  Eigen::Vector4d q_wc{1, 0, 0, 0};
};

enum class LandmarkKind { InverseScaling, InverseDepth, Xyz, AnchoredInverseScaling };

/// Name used in configuration and outputs: "inverse_scaling", "inverse_depth", "xyz",
/// "anchored_inverse_scaling".
std::string landmarkKindName(LandmarkKind k);

/// Prior used by undelayed initialisation along the viewing ray. For inverse scaling and
/// inverse depth it is a Gaussian on the inverse distance whose 2-sigma region reaches 0
/// (a point at infinity); XYZ puts a Gaussian on the depth instead.
struct LandmarkPrior {
  double inverse_depth_mean = 0.5;   ///< inverse scaling w / inverse depth rho mean [1/m]; typical 0.1-1
  double inverse_depth_sigma = 0.5;  ///< its standard deviation [1/m]; >= mean / 2 so that 0 is within 2 sigma
  double depth_mean = 2.0;           ///< XYZ only: depth along the optical axis [m]
  double depth_sigma = 1.0;          ///< XYZ only: its standard deviation [m]
};

/// A new landmark and what its initial covariance needs: the EKF forms
///   P_ll = J_x_cam P_cam J_x_cam^T + J_x_noise noise_cov J_x_noise^T,  P_l* = J_x_cam P_cam*
/// where cam = (r_wc, q_wc), 7 components.
struct LandmarkInit {
  Eigen::VectorXd x;               ///< parameters, size() entries
  Eigen::MatrixXd J_x_cam;         ///< size() x 7: w.r.t. (r_wc, q_wc)
  Eigen::MatrixXd J_x_noise;       ///< size() x k: w.r.t. the initialisation noise (pixel u, v, then the prior)
  Eigen::MatrixXd noise_cov;       ///< k x k covariance of that noise
};

/// Prediction of a landmark's pixel and its Jacobians.
struct LandmarkPrediction {
  Eigen::Vector2d uv{0, 0};                 ///< predicted pixel [px]
  Eigen::Matrix<double, 2, 7> J_uv_cam;     ///< w.r.t. (r_wc, q_wc)
  Eigen::MatrixXd J_uv_x;                   ///< 2 x size(): w.r.t. the landmark's parameters
  double depth = 0.0;                       ///< z of the point (or of its direction, at infinity) in the camera frame, up to a positive scale
};

class LandmarkModel {
 public:
  virtual ~LandmarkModel() = default;
  virtual LandmarkKind kind() const = 0;
  /// Number of parameters (4, 6, 3, 7).
  virtual int size() const = 0;

  /// Undelayed initialisation from pixel uv with pixel noise sigma_px [px] seen from pose T.
  virtual LandmarkInit initialize(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Vector2d& uv,
                                  double sigma_px, const LandmarkPrior& prior) const = 0;

  /// Predict the pixel of landmark x seen from T. Returns false (and leaves *out partly set)
  /// when the point is not in front of the camera (depth <= 0).
  virtual bool predict(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Ref<const Eigen::VectorXd>& x,
                       LandmarkPrediction* out) const = 0;

  /// Euclidean world point of x and J_p_x (3 x size()). Returns false when x is not
  /// representable as a finite point (inverse scaling w ~ 0, inverse depth rho ~ 0).
  virtual bool toEuclidean(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Vector3d* p_w,
                           Eigen::MatrixXd* J_p_x = nullptr) const = 0;
};

/// The model of a kind (shared, stateless).
const LandmarkModel& landmarkModel(LandmarkKind k);

}  // namespace slam
