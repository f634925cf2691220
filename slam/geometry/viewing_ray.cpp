// Viewing ray of a pixel; derivation in docs/projective.md.
#include "slam/geometry/viewing_ray.hpp"

namespace slam {

UncertainLine viewingRay(const Pinhole& cam, const SE3& T_wc, const Mat6& P_pose,
                         const Eigen::Vector2d& uv, double sigma_px,
                         Eigen::Matrix<double, 6, 6>* J_L_pose_out,
                         Eigen::Matrix<double, 6, 2>* J_L_uv_out) {
  Eigen::Matrix<double, 3, 2> J_r_uv;
  const Vec3 r = backProject(cam, uv, &J_r_uv);
  const Mat3& R = T_wc.R;
  const Vec3& t = T_wc.t;
  const Vec3 dir = R * r;
  const Mat3 t_x = hat(t);

  // R Exp(dtheta) r = R r - R [r]x dtheta; t + dp enters only the moment t x dir.
  const Mat3 J_dir_theta = -R * hat(r);
  Mat6 J_L_pose;
  J_L_pose.topLeftCorner<3, 3>().setZero();
  J_L_pose.topRightCorner<3, 3>() = J_dir_theta;
  J_L_pose.bottomLeftCorner<3, 3>() = -hat(dir);
  J_L_pose.bottomRightCorner<3, 3>() = t_x * J_dir_theta;

  Eigen::Matrix<double, 6, 2> J_L_uv;
  J_L_uv.topRows<3>() = R * J_r_uv;
  J_L_uv.bottomRows<3>() = t_x * J_L_uv.topRows<3>();

  UncertainLine out;
  out.L << dir, t.cross(dir);
  const Mat6 cov = J_L_pose * P_pose * J_L_pose.transpose() +
                   (sigma_px * sigma_px) * J_L_uv * J_L_uv.transpose();
  out.cov = 0.5 * (cov + cov.transpose());
  if (J_L_pose_out) *J_L_pose_out = J_L_pose;
  if (J_L_uv_out) *J_L_uv_out = J_L_uv;
  return out;
}

}  // namespace slam
