// Models of the visual-inertial EKF; derivations in docs/vislam.md, "The estimator".
#include "slam/vislam/stereo_model.hpp"

#include <cmath>
#include <sstream>

namespace slam {

std::string validateStereoRig(const StereoRig& rig) {
  std::ostringstream os;
  auto positive = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v > 0.0) && os.tellp() == 0) os << name << " must be finite and > 0, got " << v;
  };
  positive("fx", rig.fx);
  positive("fy", rig.fy);
  positive("baseline b", rig.b);
  if (os.tellp() == 0 && !(std::isfinite(rig.cx) && std::isfinite(rig.cy)))
    os << "the principal point must be finite, got (" << rig.cx << ", " << rig.cy << ")";
  if (os.tellp() == 0 && (rig.width <= 0 || rig.height <= 0))
    os << "the image size must be positive, got " << rig.width << " x " << rig.height;
  if (os.tellp() == 0) {
    const double orth = (rig.T_imu_cam.R.transpose() * rig.T_imu_cam.R - Mat3::Identity()).norm();
    if (!(orth < 1e-6) || !(rig.T_imu_cam.R.determinant() > 0.0) || !rig.T_imu_cam.t.allFinite())
      os << "T_imu_cam must be a rigid transform (orthonormal rotation, det +1, finite translation)";
  }
  return os.str();
}

Eigen::Matrix4d stereoMatrix(const StereoRig& r) {
  Eigen::Matrix4d K;
  K << r.fx, 0, r.cx, 0,  //
      0, r.fy, r.cy, 0,   //
      r.fx, 0, r.cx, -r.fx * r.b,  //
      0, r.fy, r.cy, 0;
  return K;
}

Mat6 se3Adjoint(const SE3& T) {
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<3, 3>() = T.R;
  A.topRightCorner<3, 3>() = hat(T.t) * T.R;
  A.bottomRightCorner<3, 3>() = T.R;
  return A;
}

Mat6 se3CurlyHat(const Vec6& xi) {
  Mat6 C = Mat6::Zero();
  C.topLeftCorner<3, 3>() = hat(xi.tail<3>());
  C.topRightCorner<3, 3>() = hat(xi.head<3>());
  C.bottomRightCorner<3, 3>() = hat(xi.tail<3>());
  return C;
}

SE3 liePlus(const SE3& T, const Vec6& xi) { return compose(T, se3Exp(xi)); }

Vec6 lieMinus(const SE3& Ta, const SE3& Tb) { return se3Log(compose(inverse(Tb), Ta)); }

SE3 predictImuPose(const SE3& T_wi, const Vec6& u, double tau, Mat6* J_next_T, Mat6* J_next_u) {
  const Vec6 xi = tau * u;
  const SE3 step = se3Exp(xi);
  if (J_next_T) *J_next_T = se3Adjoint(inverse(step));
  if (J_next_u) *J_next_u = tau * se3RightJacobian(xi);
  SE3 next = compose(T_wi, step);
  return next;
}

Mat6 cameraNeesJacobian(const SE3& T_wi, const SE3& T_imu_cam) {
  const SE3 T_wc = compose(T_wi, T_imu_cam);
  Mat6 D = Mat6::Identity();
  D.topLeftCorner<3, 3>() = T_wc.R;
  return D * se3Adjoint(inverse(T_imu_cam));
}

Vec3 cameraPoint(const StereoRig& rig, const SE3& T_wi, const Vec3& m_w) {
  const Vec3 q_i = T_wi.R.transpose() * (m_w - T_wi.t);
  return rig.T_imu_cam.R.transpose() * (q_i - rig.T_imu_cam.t);
}

Vec4 stereoProject(const StereoRig& rig, const SE3& T_wi, const Vec3& m_w, Mat46* J_z_T, Mat43* J_z_m,
                   Vec3* p_c_out) {
  const Mat3 R_ci = rig.T_imu_cam.R.transpose();
  const Vec3 q_i = T_wi.R.transpose() * (m_w - T_wi.t);
  const Vec3 p = R_ci * (q_i - rig.T_imu_cam.t);
  if (p_c_out) *p_c_out = p;
  const double iz = 1.0 / p.z();
  const double xn = p.x() * iz, yn = p.y() * iz;
  Vec4 z;
  z << rig.fx * xn + rig.cx, rig.fy * yn + rig.cy, rig.fx * (xn - rig.b * iz) + rig.cx, rig.fy * yn + rig.cy;
  if (J_z_T || J_z_m) {
    // d z / d p_c: rows uL, vL, uR, vR.
    Mat43 J_z_p;
    J_z_p << rig.fx * iz, 0, -rig.fx * xn * iz,  //
        0, rig.fy * iz, -rig.fy * yn * iz,       //
        rig.fx * iz, 0, -rig.fx * (p.x() - rig.b) * iz * iz,  //
        0, rig.fy * iz, -rig.fy * yn * iz;
    if (J_z_T) {
      // T exp(xi^) moves q_i to exp(-xi^) q_i = q_i - rho + [q_i]x phi.
      Mat36 J_q_T;
      J_q_T << -Mat3::Identity(), hat(q_i);
      *J_z_T = J_z_p * R_ci * J_q_T;
    }
    if (J_z_m) *J_z_m = J_z_p * R_ci * T_wi.R.transpose();
  }
  return z;
}

Vec3 stereoTriangulate(const StereoRig& rig, const SE3& T_wi, const Vec4& z, Mat34* J_m_z, Mat36* J_m_T) {
  const double d = z(0) - z(2);
  const double v = 0.5 * (z(1) + z(3));
  const double s = rig.b / d;  // depth / fx
  const double ax = z(0) - rig.cx, ay = (v - rig.cy) * rig.fx / rig.fy;
  const Vec3 p_c(ax * s, ay * s, rig.fx * s);
  const Vec3 q_i = rig.T_imu_cam.R * p_c + rig.T_imu_cam.t;
  const Vec3 m_w = T_wi.R * q_i + T_wi.t;
  if (J_m_z) {
    const double ds = rig.b / (d * d);  // d s / d uR = -d s / d uL
    Mat34 J_p_z;
    J_p_z << s - ax * ds, 0, ax * ds, 0,                                      //
        -ay * ds, 0.5 * rig.fx / rig.fy * s, ay * ds, 0.5 * rig.fx / rig.fy * s,  //
        -rig.fx * ds, 0, rig.fx * ds, 0;
    *J_m_z = T_wi.R * rig.T_imu_cam.R * J_p_z;
  }
  if (J_m_T) *J_m_T << T_wi.R, -T_wi.R * hat(q_i);
  return m_w;
}

Vec3 anchoredFromStereo(const StereoRig& rig, const Vec4& z, Mat34* J_psi_z) {
  const double k = 1.0 / (rig.fx * rig.b);
  if (J_psi_z) {
    *J_psi_z << 1.0 / rig.fx, 0, 0, 0,  //
        0, 0.5 / rig.fy, 0, 0.5 / rig.fy,  //
        k, 0, -k, 0;
  }
  return Vec3((z(0) - rig.cx) / rig.fx, (0.5 * (z(1) + z(3)) - rig.cy) / rig.fy, (z(0) - z(2)) * k);
}

Vec3 anchoredPoint(const SE3& T_wa, const Vec3& psi, Mat36* J_m_A, Mat3* J_m_psi) {
  const double r = 1.0 / psi(2);
  const Vec3 m = T_wa.t + T_wa.R * Vec3(psi(0) * r, psi(1) * r, r);
  if (J_m_A) *J_m_A << Mat3::Identity(), -hat(m);  // exp(xi^) m = m + rho_xi + phi x m
  if (J_m_psi) {
    Mat3 J;
    J << r, 0, -psi(0) * r * r,  //
        0, r, -psi(1) * r * r,     //
        0, 0, -r * r;
    *J_m_psi = T_wa.R * J;
  }
  return m;
}

Vec3 anchoredCameraRay(const StereoRig& rig, const SE3& T_wi, const SE3& T_wa, const Vec3& psi) {
  const SE3 T_wc = compose(T_wi, rig.T_imu_cam);
  return T_wc.R.transpose() * (T_wa.R * Vec3(psi(0), psi(1), 1.0) + psi(2) * (T_wa.t - T_wc.t));
}

Vec4 stereoProjectAnchored(const StereoRig& rig, const SE3& T_wi, const SE3& T_wa, const Vec3& psi, Mat46* J_z_T,
                           Mat46* J_z_A, Mat43* J_z_psi) {
  const SE3 T_wc = compose(T_wi, rig.T_imu_cam);
  const Vec3 mbar(psi(0), psi(1), 1.0);
  const double rho = psi(2);
  const Vec3 x = T_wc.R.transpose() * (T_wa.R * mbar + rho * (T_wa.t - T_wc.t));  // rho p_c
  const double X = x(0), Y = x(1), Z = x(2), iz = 1.0 / Z;
  Vec4 z;
  z << rig.fx * X * iz + rig.cx, rig.fy * Y * iz + rig.cy, rig.fx * (X - rho * rig.b) * iz + rig.cx,
      rig.fy * Y * iz + rig.cy;
  if (J_z_T || J_z_A || J_z_psi) {
    // d z / d [X Y Z rho]; vR = vL.
    Eigen::Matrix<double, 4, 4> G;
    G << rig.fx * iz, 0, -rig.fx * X * iz * iz, 0,  //
        0, rig.fy * iz, -rig.fy * Y * iz * iz, 0,       //
        rig.fx * iz, 0, -rig.fx * (X - rho * rig.b) * iz * iz, -rig.fx * rig.b * iz,  //
        0, rig.fy * iz, -rig.fy * Y * iz * iz, 0;
    const Mat43 Gx = G.leftCols<3>();
    if (J_z_T || J_z_A) {
      // x = R_wc^T (w - rho t_wc) with w = R_wa mbar + rho t_wa. Under the left errors
      // T_wa <- exp(xi_A^) T_wa and T_wc <- exp(xi_T^) T_wc (T_wc = T_wi T_ic carries T_wi's left
      // error unchanged) x moves by R_wc^T [rho I, -[w]x] (xi_A - xi_T) to first order.
      const Vec3 w = T_wa.R * mbar + rho * T_wa.t;
      Mat36 D;
      D << rho * Mat3::Identity(), -hat(w);
      const Mat46 JA = Gx * T_wc.R.transpose() * D;
      if (J_z_A) *J_z_A = JA;
      if (J_z_T) *J_z_T = -JA;
    }
    if (J_z_psi) {
      Mat3 Dx;
      Dx << T_wc.R.transpose() * T_wa.R.col(0), T_wc.R.transpose() * T_wa.R.col(1),
          T_wc.R.transpose() * (T_wa.t - T_wc.t);
      *J_z_psi = Gx * Dx;
      J_z_psi->col(2) += G.col(3);
    }
  }
  return z;
}

}  // namespace slam
