// Epipolar residual and test; derivation in docs/projective.md.
#include "slam/geometry/epipolar.hpp"

namespace slam {

double epipolarResidual(const Pinhole& cam, const SE3& T_wc1, const Eigen::Vector2d& uv1,
                        const SE3& T_wc2, const Eigen::Vector2d& uv2,
                        Eigen::Matrix<double, 1, 6>* J_e_T1, Eigen::Matrix<double, 1, 2>* J_e_uv1,
                        Eigen::Matrix<double, 1, 6>* J_e_T2, Eigen::Matrix<double, 1, 2>* J_e_uv2) {
  Eigen::Matrix<double, 3, 2> J_x_uv;  // the same for both pixels
  const Vec3 x1 = backProject(cam, uv1, &J_x_uv);
  const Vec3 x2 = backProject(cam, uv2);
  const Vec3 d1 = T_wc1.R * x1;
  const Vec3 d2 = T_wc2.R * x2;
  const Vec3 c = T_wc1.t - T_wc2.t;
  // e = d2 . (c x d1): triple product, so de/dd1 = (d2 x c)^T, de/dd2 = (c x d1)^T,
  // de/dc = (d1 x d2)^T; d_i = R_i x_i moves by -R_i [x_i]x dtheta_i.
  const Vec3 g1 = d2.cross(c);
  const Vec3 g2 = c.cross(d1);
  const Vec3 gc = d1.cross(d2);
  if (J_e_T1) {
    J_e_T1->leftCols<3>() = gc.transpose();
    J_e_T1->rightCols<3>() = -g1.transpose() * T_wc1.R * hat(x1);
  }
  if (J_e_T2) {
    J_e_T2->leftCols<3>() = -gc.transpose();
    J_e_T2->rightCols<3>() = -g2.transpose() * T_wc2.R * hat(x2);
  }
  if (J_e_uv1) *J_e_uv1 = g1.transpose() * T_wc1.R * J_x_uv;
  if (J_e_uv2) *J_e_uv2 = g2.transpose() * T_wc2.R * J_x_uv;
  return d2.dot(g2);
}

EpipolarTest epipolarTest(const Pinhole& cam, const SE3& T_wc1, const Mat6& P1,
                          const Eigen::Vector2d& uv1, const SE3& T_wc2, const Mat6& P2,
                          const Eigen::Vector2d& uv2, double sigma_px) {
  Eigen::Matrix<double, 1, 6> J_T1, J_T2;
  Eigen::Matrix<double, 1, 2> J_uv1, J_uv2;
  const double e = epipolarResidual(cam, T_wc1, uv1, T_wc2, uv2, &J_T1, &J_uv1, &J_T2, &J_uv2);
  const double var = (J_T1 * P1 * J_T1.transpose())(0, 0) + (J_T2 * P2 * J_T2.transpose())(0, 0) +
                     sigma_px * sigma_px * (J_uv1.squaredNorm() + J_uv2.squaredNorm());
  EpipolarTest out;
  // Epipolar line of uv1 in image 2, in pixels: l = K^{-T} E x1 with E x1 = R_2^T (c x d1);
  // uv2 = [u v 1] gives [u v 1] l = e, so the distance is |e| / |(l_0, l_1)|.
  const Vec3 c = T_wc1.t - T_wc2.t;
  const Vec3 Ex1 = T_wc2.R.transpose() * c.cross(T_wc1.R * backProject(cam, uv1));
  // K^{-T} for K = [fx 0 cx ; 0 fy cy ; 0 0 1]: l = (a/fx, b/fy, c - cx a/fx - cy b/fy).
  const Vec3 l(Ex1(0) / cam.fx, Ex1(1) / cam.fy,
               Ex1(2) - cam.cx * Ex1(0) / cam.fx - cam.cy * Ex1(1) / cam.fy);
  out.distance_px = std::abs(e) / l.head<2>().norm();
  if (std::isfinite(var) && std::isfinite(e) && var > 0.0) {
    out.T = e * e / var;
    out.ok = true;
  }
  return out;
}

}  // namespace slam
