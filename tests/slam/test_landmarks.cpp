// Tests of slam/landmarks: every Jacobian of the four parametrizations (inverse scaling,
// anchored inverse scaling, inverse depth, XYZ) against central differences on the raw 7 camera components and the
// landmark parameters, at ordinary and hard points (w = 0, tiny, negative; image corners;
// |q| = 1.01; camera at the origin and 2.5 km away; azimuth at +-pi), and the properties that
// tie the models together (re-projection of an initialisation, same pixel for the same
// point, depth on the ray, the sign of depth, the linearity index).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/landmarks/anchored_inverse_scaling.hpp"
#include "slam/landmarks/inverse_depth.hpp"
#include "slam/landmarks/inverse_scaling.hpp"
#include "slam/landmarks/landmark_model.hpp"
#include "slam/landmarks/xyz_point.hpp"
#include "tests/slam/camera_pose_vector.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;
using Vec7 = Eigen::Matrix<double, 7, 1>;

namespace {

const double kPi = std::acos(-1.0);
const LandmarkKind kKinds[] = {LandmarkKind::InverseScaling, LandmarkKind::InverseDepth,
                               LandmarkKind::Xyz, LandmarkKind::AnchoredInverseScaling};

using slam_test::camPose;
using slam_test::camVector;

// Looking along world +x (camera z = world x, camera x = world -y, camera y = world -z),
// then turned by theta (right perturbation).
Vec4 lookingAlongX(const Vec3& theta) {
  Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitZ();
  R.col(2) = Vec3::UnitX();
  return rotationToQuat(R * so3Exp(theta));
}

struct NamedPose {
  const char* name;
  CameraPoseQ T;
};

// The camera poses of the Jacobian tests: at the origin, ordinary, far away, with |q| = 1.01.
std::vector<NamedPose> testPoses() {
  std::vector<NamedPose> out;
  out.push_back({"origin, identity", CameraPoseQ{}});
  out.push_back({"origin, along x", CameraPoseQ{Vec3::Zero(), lookingAlongX(Vec3::Zero())}});
  out.push_back({"ordinary", CameraPoseQ{Vec3(1.2, -0.7, 1.5), lookingAlongX(Vec3(0.3, -0.5, 1.1))}});
  out.push_back({"far away", CameraPoseQ{Vec3(2000.0, -1500.0, 300.0), lookingAlongX(Vec3(-0.2, 0.4, 0.1))}});
  out.push_back({"|q| = 1.01", CameraPoseQ{Vec3(0.4, 2.0, -0.3), 1.01 * lookingAlongX(Vec3(0.7, 0.2, -0.4))}});
  return out;
}

// Ordinary pixels, the principal point and the extreme corners of the image area.
std::vector<Vec2> testPixels(const Pinhole& cam) {
  return {Vec2(cam.cx, cam.cy), Vec2(100.3, 400.7), Vec2(-0.5, -0.5),
          Vec2(cam.width - 0.5, cam.height - 0.5), Vec2(cam.width - 0.5, -0.5)};
}

// Prior values of w / rho (the nominal value at initialisation) and of the XYZ depth.
std::vector<double> inversePriorValues() { return {0.5, 3.0, 0.0, 1e-12, -0.3}; }
std::vector<double> depthPriorValues() { return {2.0, 0.05, 150.0}; }
std::vector<double> priorValues(LandmarkKind k) {
  return k == LandmarkKind::Xyz ? depthPriorValues() : inversePriorValues();
}

LandmarkPrior priorWith(LandmarkKind k, double value) {
  LandmarkPrior prior;
  if (k == LandmarkKind::Xyz) {
    prior.depth_mean = value;
  } else {
    prior.inverse_depth_mean = value;
  }
  return prior;
}

// The difference of two parameter vectors, with the inverse depth azimuth (entry 3) wrapped
// to (-pi, pi], so that a numeric derivative across theta = +-pi stays meaningful.
struct ParamMinus {
  LandmarkKind kind;
  Eigen::VectorXd operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    Eigen::VectorXd d = a - b;
    if (kind == LandmarkKind::InverseDepth) d(3) = std::remainder(d(3), 2.0 * kPi);
    return d;
  }
};

// Central differences with a step per input component, outputs compared with minus.
// Returns the numeric Jacobian; *tol receives the tolerance of the comparison: rel times the
// size of the Jacobian plus the rounding of the outputs, ~eps |y| / h (entries range from
// 1e-3 to 1e6 here, outputs up to 2.5e3).
template <class F, class X, class Minus>
Eigen::MatrixXd numericJacobianSteps(F f, const X& x, const Eigen::VectorXd& steps, Minus minus,
                                     double rel, double* tol) {
  const Eigen::VectorXd y0 = f(x);
  Eigen::MatrixXd J(y0.size(), x.size());
  double rounding = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    X xp = x, xm = x;
    xp(i) += steps(i);
    xm(i) -= steps(i);
    const Eigen::VectorXd yp = f(xp), ym = f(xm);
    J.col(i) = (minus(yp, y0) - minus(ym, y0)) / (2.0 * steps(i));
    rounding = std::max(rounding, 1e-14 * std::max(1.0, y0.cwiseAbs().maxCoeff()) / steps(i));
  }
  *tol = rel * std::max(1.0, J.cwiseAbs().maxCoeff()) + rounding;
  return J;
}

// Steps for the raw camera vector (r_wc, q_wc): 1e-6 relative on the position, so a camera
// 2.5 km away is not lost to rounding, and 1e-6 on the quaternion.
Eigen::VectorXd camSteps(const CameraPoseQ& T) {
  Eigen::VectorXd h = Eigen::VectorXd::Constant(7, 1e-6);
  h.head<3>().setConstant(1e-6 * std::max(1.0, T.r_wc.norm()));
  return h;
}

// Steps for landmark parameters seen from T: 1e-6 relative on positions and angles, and on the
// inverse scale w / rho 1e-6 divided by the lever arm it multiplies (|r_wc|, |x0 - r_wc|), so
// that the second-order term stays below the tolerance.
Eigen::VectorXd paramSteps(LandmarkKind k, const Eigen::VectorXd& x, const CameraPoseQ& T) {
  Eigen::VectorXd h(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) h(i) = 1e-6 * std::max(1.0, std::abs(x(i)));
  if (k == LandmarkKind::InverseScaling) h(3) = 1e-6 / std::max(1.0, T.r_wc.norm());
  if (k == LandmarkKind::InverseDepth) h(5) = 1e-6 / std::max(1.0, (x.head<3>() - T.r_wc).norm());
  if (k == LandmarkKind::AnchoredInverseScaling) {
    h.head<3>().setConstant(1e-6 * std::max(1.0, x.head<3>().norm()) / std::max(1.0, std::abs(x(6))));
    h(6) = 1e-6 / std::max(1.0, (x.head<3>() - T.r_wc).norm());
  }
  return h;
}

Eigen::VectorXd initX(const LandmarkModel& model, const Pinhole& cam, const CameraPoseQ& T,
                      const Vec2& uv, const LandmarkPrior& prior) {
  return model.initialize(cam, T, uv, 1.0, prior).x;
}

// Landmarks seen from a second pose: initialised from pose T0 (pixel uv, prior value v) or
// given explicitly.
struct TestLandmark {
  std::string name;
  Eigen::VectorXd x;
};

std::vector<TestLandmark> testLandmarks(LandmarkKind k, const Pinhole& cam) {
  const LandmarkModel& model = landmarkModel(k);
  const CameraPoseQ T0{Vec3(0.3, 0.2, 1.0), lookingAlongX(Vec3(0.05, 0.1, -0.2))};
  std::vector<TestLandmark> out;
  for (double v : priorValues(k)) {
    for (const Vec2& uv : {Vec2(200.2, 150.9), Vec2(-0.5, 479.5)}) {
      out.push_back({"init value " + std::to_string(v) + " uv " + std::to_string(uv.x()),
                     initX(model, cam, T0, uv, priorWith(k, v))});
    }
  }
  if (k == LandmarkKind::InverseDepth) {
    // Rays at the azimuth wrap and a steep one.
    for (double theta : {kPi, -kPi, kPi - 1e-9, 0.0}) {
      Eigen::VectorXd x(6);
      x << 1.0, -0.5, 0.8, theta, theta == 0.0 ? 1.4 : -0.1, 0.2;
      out.push_back({"explicit theta " + std::to_string(theta), x});
    }
  }
  if (k == LandmarkKind::InverseScaling) {
    Eigen::VectorXd x(4);
    x << -2.0, 0.5, 0.3, 0.0;  // at infinity along world -x
    out.push_back({"explicit w = 0", x});
  }
  if (k == LandmarkKind::AnchoredInverseScaling) {
    Eigen::VectorXd x(7);
    x << 1.5, -2.0, 0.7, -2.0, 0.5, 0.3, 0.0;  // at infinity along world -x, anchor away from the origin
    out.push_back({"explicit w = 0", x});
    x(6) = 0.4;
    out.push_back({"explicit w = 0.4", x});
  }
  return out;
}

}  // namespace

TEST_CASE("landmark kinds have their names, sizes and models", "[landmarks][unit]") {
  CHECK(landmarkKindName(LandmarkKind::InverseScaling) == "inverse_scaling");
  CHECK(landmarkKindName(LandmarkKind::InverseDepth) == "inverse_depth");
  CHECK(landmarkKindName(LandmarkKind::Xyz) == "xyz");
  CHECK(landmarkKindName(LandmarkKind::AnchoredInverseScaling) == "anchored_inverse_scaling");
  CHECK(landmarkModel(LandmarkKind::AnchoredInverseScaling).size() == 7);
  CHECK(landmarkModel(LandmarkKind::InverseScaling).size() == 4);
  CHECK(landmarkModel(LandmarkKind::InverseDepth).size() == 6);
  CHECK(landmarkModel(LandmarkKind::Xyz).size() == 3);
  for (LandmarkKind k : kKinds) {
    CHECK(landmarkModel(k).kind() == k);
    CHECK(&landmarkModel(k) == &landmarkModel(k));
  }
}

TEST_CASE("initialisation Jacobians match central differences", "[landmarks][jacobian]") {
  const Pinhole cam;
  for (LandmarkKind k : kKinds) {
    const LandmarkModel& model = landmarkModel(k);
    for (const NamedPose& pose : testPoses()) {
      for (const Vec2& uv : testPixels(cam)) {
        for (double v : priorValues(k)) {
          INFO(landmarkKindName(k) << ", pose " << pose.name << ", uv " << uv.transpose()
                                   << ", prior value " << v);
          const LandmarkPrior prior = priorWith(k, v);
          const Vec3 a = quatToRotation(pose.T.q_wc) * backProject(cam, uv);
          if (k == LandmarkKind::InverseDepth && a.head<2>().norm() < 1e-3 * a.norm()) {
            continue;  // straight up or down: the azimuth is singular (tested separately)
          }
          const LandmarkInit init = model.initialize(cam, pose.T, uv, 1.5, prior);
          REQUIRE(init.x.size() == model.size());
          REQUIRE(init.J_x_cam.rows() == model.size());
          REQUIRE(init.J_x_cam.cols() == 7);
          REQUIRE(init.J_x_noise.rows() == model.size());
          REQUIRE(init.J_x_noise.cols() == 3);
          REQUIRE(init.noise_cov.rows() == 3);

          double tol = 0.0;
          const Eigen::MatrixXd J_cam_num = numericJacobianSteps(
              [&](const Vec7& c) { return initX(model, cam, camPose(c), uv, prior); },
              camVector(pose.T), camSteps(pose.T), ParamMinus{k}, 1e-7, &tol);
          CHECK_MATRIX_NEAR(init.J_x_cam, J_cam_num, tol);

          const Eigen::Vector3d n0(uv.x(), uv.y(), v);
          const Eigen::MatrixXd J_noise_num = numericJacobianSteps(
              [&](const Eigen::Vector3d& n) {
                return initX(model, cam, pose.T, n.head<2>(), priorWith(k, n(2)));
              },
              n0, Eigen::VectorXd::Constant(3, 1e-6), ParamMinus{k}, 1e-7, &tol);
          CHECK_MATRIX_NEAR(init.J_x_noise, J_noise_num, tol);
        }
      }
    }
  }
}

TEST_CASE("initialisation noise covariance is diag(sigma_px^2, sigma_px^2, prior sigma^2)",
          "[landmarks][unit]") {
  const Pinhole cam;
  LandmarkPrior prior;
  prior.inverse_depth_sigma = 0.4;
  prior.depth_sigma = 1.7;
  for (LandmarkKind k : kKinds) {
    const LandmarkInit init = landmarkModel(k).initialize(cam, CameraPoseQ{}, Vec2(10, 20), 2.0, prior);
    const double s = k == LandmarkKind::Xyz ? 1.7 : 0.4;
    CHECK_MATRIX_NEAR(init.noise_cov, Eigen::Vector3d(4.0, 4.0, s * s).asDiagonal().toDenseMatrix(), 1e-15);
  }
}

TEST_CASE("initialisation ignores |q|: the radial quaternion direction has no effect",
          "[landmarks][unit]") {
  const Pinhole cam;
  const CameraPoseQ T{Vec3(0.4, 2.0, -0.3), lookingAlongX(Vec3(0.7, 0.2, -0.4))};
  CameraPoseQ T_scaled = T;
  T_scaled.q_wc *= 1.01;
  for (LandmarkKind k : kKinds) {
    INFO(landmarkKindName(k));
    const LandmarkModel& model = landmarkModel(k);
    const LandmarkInit a = model.initialize(cam, T, Vec2(100.3, 400.7), 1.0, LandmarkPrior{});
    const LandmarkInit b = model.initialize(cam, T_scaled, Vec2(100.3, 400.7), 1.0, LandmarkPrior{});
    CHECK_MATRIX_NEAR(b.x, a.x, 1e-12);
    CHECK_MATRIX_NEAR(b.J_x_cam.rightCols<4>() * T_scaled.q_wc, Eigen::VectorXd::Zero(model.size()), 1e-12);
  }
}

TEST_CASE("prediction Jacobians match central differences", "[landmarks][jacobian]") {
  const Pinhole cam;
  for (LandmarkKind k : kKinds) {
    const LandmarkModel& model = landmarkModel(k);
    for (const TestLandmark& lm : testLandmarks(k, cam)) {
      for (const NamedPose& pose : testPoses()) {
        INFO(landmarkKindName(k) << ", landmark " << lm.name << " x = " << lm.x.transpose()
                                 << ", pose " << pose.name);
        LandmarkPrediction pred;
        model.predict(cam, pose.T, lm.x, &pred);
        if (pred.depth == 0.0) continue;  // no pixel (does not happen for these points)
        REQUIRE(pred.J_uv_x.rows() == 2);
        REQUIRE(pred.J_uv_x.cols() == model.size());
        auto uvOf = [&](const CameraPoseQ& T, const Eigen::VectorXd& x) {
          LandmarkPrediction p;
          model.predict(cam, T, x, &p);
          return Eigen::Vector2d(p.uv);
        };
        double tol = 0.0;
        const Eigen::MatrixXd J_cam_num = numericJacobianSteps(
            [&](const Vec7& c) { return Eigen::VectorXd(uvOf(camPose(c), lm.x)); },
            camVector(pose.T), camSteps(pose.T), EuclideanMinus{}, 1e-7, &tol);
        CHECK_MATRIX_NEAR(pred.J_uv_cam, J_cam_num, tol);
        const Eigen::MatrixXd J_x_num = numericJacobianSteps(
            [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(uvOf(pose.T, x)); }, lm.x,
            paramSteps(k, lm.x, pose.T), EuclideanMinus{}, 1e-7, &tol);
        CHECK_MATRIX_NEAR(pred.J_uv_x, J_x_num, tol);
      }
    }
  }
}

TEST_CASE("prediction of an initialisation returns the pixel for any prior value",
          "[landmarks][unit]") {
  const Pinhole cam;
  for (LandmarkKind k : kKinds) {
    const LandmarkModel& model = landmarkModel(k);
    for (const NamedPose& pose : testPoses()) {
      for (const Vec2& uv : testPixels(cam)) {
        for (double v : priorValues(k)) {
          INFO(landmarkKindName(k) << ", pose " << pose.name << ", uv " << uv.transpose() << ", value " << v);
          const LandmarkInit init = model.initialize(cam, pose.T, uv, 1.0, priorWith(k, v));
          LandmarkPrediction pred;
          const bool in_front = model.predict(cam, pose.T, init.x, &pred);
          CHECK_MATRIX_NEAR(pred.uv, uv, 1e-8 * std::max(1.0, pose.T.r_wc.norm()));
          // A negative inverse scale puts the Euclidean point behind the camera; w = 0 is a
          // direction in front of it.
          CHECK(in_front == (v >= 0.0));
          CHECK((pred.depth > 0.0) == (v >= 0.0));
        }
      }
    }
  }
}

TEST_CASE("prediction ignores |q| and the pixel is invariant under scaling of the quaternion",
          "[landmarks][unit]") {
  const Pinhole cam;
  const CameraPoseQ T{Vec3(0.4, 2.0, -0.3), lookingAlongX(Vec3(0.7, 0.2, -0.4))};
  CameraPoseQ T_scaled = T;
  T_scaled.q_wc *= 1.01;
  for (LandmarkKind k : kKinds) {
    for (const TestLandmark& lm : testLandmarks(k, cam)) {
      INFO(landmarkKindName(k) << ", " << lm.name);
      LandmarkPrediction a, b;
      const bool fa = landmarkModel(k).predict(cam, T, lm.x, &a);
      const bool fb = landmarkModel(k).predict(cam, T_scaled, lm.x, &b);
      CHECK(fa == fb);
      CHECK_MATRIX_NEAR(b.uv, a.uv, 1e-9);
      CHECK(b.depth == Approx(1.01 * 1.01 * a.depth).epsilon(1e-12));
    }
  }
}

TEST_CASE("the four models predict the same pixel and Jacobians for the same point",
          "[landmarks][unit]") {
  const Pinhole cam;
  const CameraPoseQ T_view{Vec3(1.2, -0.7, 1.5), lookingAlongX(Vec3(0.03, -0.05, 0.1))};
  const Vec3 x0(-0.5, 0.4, 1.1);  // inverse depth anchor
  const LandmarkModel& is = landmarkModel(LandmarkKind::InverseScaling);
  const LandmarkModel& id = landmarkModel(LandmarkKind::InverseDepth);
  const LandmarkModel& xyz = landmarkModel(LandmarkKind::Xyz);
  const LandmarkModel& ais = landmarkModel(LandmarkKind::AnchoredInverseScaling);
  for (const Vec3& p : {Vec3(6.0, -1.0, 2.0), Vec3(40.0, 3.0, -2.0), Vec3(3.0, -0.5, 1.6)}) {
    for (double scale_sign : {1.0, -1.0}) {
      INFO("p = " << p.transpose() << ", sign of w and rho " << scale_sign);
      // Inverse scaling [X' w] = w [p 1] for w of either sign.
      Eigen::VectorXd x_is(4);
      x_is << scale_sign * 0.3 * p, scale_sign * 0.3;
      // Inverse depth: p = x0 + m / rho, with m pointing away from p when rho < 0.
      const Vec3 dp = p - x0;
      const Vec3 m = scale_sign * dp.normalized();
      Eigen::VectorXd x_id(6);
      x_id << x0, std::atan2(m.y(), m.x()), std::atan2(m.z(), m.head<2>().norm()), scale_sign / dp.norm();

      Vec3 p_is, p_id;
      Eigen::MatrixXd J_p_is, J_p_id;
      REQUIRE(is.toEuclidean(x_is, &p_is, &J_p_is));
      REQUIRE(id.toEuclidean(x_id, &p_id, &J_p_id));
      CHECK_MATRIX_NEAR(p_is, p, 1e-12);
      CHECK_MATRIX_NEAR(p_id, p, 1e-12);

      LandmarkPrediction a, b, c;
      CHECK(xyz.predict(cam, T_view, p, &c));
      CHECK(is.predict(cam, T_view, x_is, &a));
      CHECK(id.predict(cam, T_view, x_id, &b));
      CHECK_MATRIX_NEAR(a.uv, c.uv, 1e-9);
      CHECK_MATRIX_NEAR(b.uv, c.uv, 1e-9);
      CHECK_MATRIX_NEAR(a.J_uv_cam, c.J_uv_cam, 1e-8);
      CHECK_MATRIX_NEAR(b.J_uv_cam, c.J_uv_cam, 1e-8);
      // Chain rule through the Euclidean point: J_uv_x = J_uv_p J_p_x.
      CHECK_MATRIX_NEAR(a.J_uv_x, c.J_uv_x * J_p_is, 1e-8);
      CHECK_MATRIX_NEAR(b.J_uv_x, c.J_uv_x * J_p_id, 1e-8);

      // Anchored inverse scaling: p = x0 + X' / w, X' = w (p - x0) for w of either sign.
      Eigen::VectorXd x_a(7);
      x_a << x0, scale_sign * 0.7 * dp, scale_sign * 0.7;
      Vec3 p_a;
      Eigen::MatrixXd J_p_a;
      REQUIRE(ais.toEuclidean(x_a, &p_a, &J_p_a));
      CHECK_MATRIX_NEAR(p_a, p, 1e-12);
      LandmarkPrediction d;
      CHECK(ais.predict(cam, T_view, x_a, &d));
      CHECK_MATRIX_NEAR(d.uv, c.uv, 1e-9);
      CHECK_MATRIX_NEAR(d.J_uv_cam, c.J_uv_cam, 1e-8);
      CHECK_MATRIX_NEAR(d.J_uv_x, c.J_uv_x * J_p_a, 1e-8);
    }
  }
}

TEST_CASE("toEuclidean of an initialisation lies on the ray at the prior's distance",
          "[landmarks][unit]") {
  const Pinhole cam;
  for (const NamedPose& pose : testPoses()) {
    const Mat3 R_wc = quatToRotation(pose.T.q_wc.normalized());
    for (const Vec2& uv : testPixels(cam)) {
      INFO("pose " << pose.name << ", uv " << uv.transpose());
      const Vec3 d_c = backProject(cam, uv);
      const double tol = 1e-9 * std::max(1.0, pose.T.r_wc.norm());
      for (double w : {0.5, 3.0, 1e-3, -0.3}) {
        Vec3 p;
        const auto& is = landmarkModel(LandmarkKind::InverseScaling);
        REQUIRE(is.toEuclidean(is.initialize(cam, pose.T, uv, 1.0, priorWith(LandmarkKind::InverseScaling, w)).x, &p));
        const Vec3 p_c = R_wc.transpose() * (p - pose.T.r_wc);
        CHECK(p_c.z() == Approx(1.0 / w).epsilon(1e-9));        // depth along the optical axis
        CHECK_MATRIX_NEAR(p_c / p_c.z(), d_c, tol * std::abs(w));  // on the ray

        const auto& ais = landmarkModel(LandmarkKind::AnchoredInverseScaling);
        REQUIRE(ais.toEuclidean(ais.initialize(cam, pose.T, uv, 1.0, priorWith(LandmarkKind::AnchoredInverseScaling, w)).x, &p));
        const Vec3 a_c = R_wc.transpose() * (p - pose.T.r_wc);
        CHECK(a_c.z() == Approx(1.0 / w).epsilon(1e-9));
        CHECK_MATRIX_NEAR(a_c / a_c.z(), d_c, tol * std::abs(w));

        const auto& id = landmarkModel(LandmarkKind::InverseDepth);
        REQUIRE(id.toEuclidean(id.initialize(cam, pose.T, uv, 1.0, priorWith(LandmarkKind::InverseDepth, w)).x, &p));
        const Vec3 q_c = R_wc.transpose() * (p - pose.T.r_wc);
        CHECK(q_c.norm() == Approx(1.0 / std::abs(w)).epsilon(1e-9));  // distance along the ray
        CHECK_MATRIX_NEAR(q_c / q_c.z(), d_c, tol * std::abs(w));
        CHECK((q_c.z() > 0.0) == (w > 0.0));
      }
      for (double depth : depthPriorValues()) {
        Vec3 p;
        const auto& xyz = landmarkModel(LandmarkKind::Xyz);
        REQUIRE(xyz.toEuclidean(xyz.initialize(cam, pose.T, uv, 1.0, priorWith(LandmarkKind::Xyz, depth)).x, &p));
        const Vec3 p_c = R_wc.transpose() * (p - pose.T.r_wc);
        CHECK(p_c.z() == Approx(depth).epsilon(1e-9));
        CHECK_MATRIX_NEAR(p_c / p_c.z(), d_c, 1e-9);
      }
    }
  }
}

TEST_CASE("toEuclidean Jacobians match central differences", "[landmarks][jacobian]") {
  struct Case {
    LandmarkKind kind;
    std::vector<double> x;
    double h;
  };
  const std::vector<Case> cases = {
      {LandmarkKind::InverseScaling, {0.3, -1.2, 0.8, 0.5}, 1e-6},
      {LandmarkKind::InverseScaling, {0.3, -1.2, 0.8, -0.25}, 1e-6},
      {LandmarkKind::InverseScaling, {0.3, -1.2, 0.8, 1e-3}, 1e-10},
      {LandmarkKind::InverseScaling, {0.0, 0.0, 0.0, 2.0}, 1e-6},
      {LandmarkKind::InverseDepth, {1.0, 2.0, -0.5, 0.7, -0.2, 0.4}, 1e-6},
      {LandmarkKind::InverseDepth, {1.0, 2.0, -0.5, kPi, 0.3, -0.4}, 1e-6},
      {LandmarkKind::InverseDepth, {1.0, 2.0, -0.5, -kPi + 1e-9, 1.5, 1e-3}, 1e-10},
      {LandmarkKind::Xyz, {4.0, -1.0, 2.0}, 1e-6},
      {LandmarkKind::AnchoredInverseScaling, {1.0, 2.0, -0.5, 0.3, -1.2, 0.8, 0.5}, 1e-6},
      {LandmarkKind::AnchoredInverseScaling, {1.0, 2.0, -0.5, 0.3, -1.2, 0.8, -0.25}, 1e-6},
      {LandmarkKind::AnchoredInverseScaling, {1.0, 2.0, -0.5, 0.3, -1.2, 0.8, 1e-3}, 1e-10},
  };
  for (const Case& c : cases) {
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(c.x.data(), static_cast<Eigen::Index>(c.x.size()));
    INFO(landmarkKindName(c.kind) << " x = " << x.transpose());
    const LandmarkModel& model = landmarkModel(c.kind);
    Vec3 p;
    Eigen::MatrixXd J;
    REQUIRE(model.toEuclidean(x, &p, &J));
    auto f = [&](const Eigen::VectorXd& y) {
      Vec3 q = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      model.toEuclidean(y, &q);
      return q;
    };
    double tol = 0.0;
    const Eigen::MatrixXd J_num = numericJacobianSteps(f, x, Eigen::VectorXd::Constant(x.size(), c.h),
                                                       EuclideanMinus{}, 1e-7, &tol);
    CHECK_MATRIX_NEAR(J, J_num, tol);
    if (c.kind == LandmarkKind::InverseDepth) {
      Eigen::Matrix<double, 3, 6> J_switch;
      CHECK_MATRIX_NEAR(inverseDepthToXyz(x, &J_switch), p, 0.0);
      CHECK_MATRIX_NEAR(J_switch, J_num, tol);
    }
  }
}

TEST_CASE("toEuclidean refuses points at or near infinity", "[landmarks][unit]") {
  const auto& is = landmarkModel(LandmarkKind::InverseScaling);
  const auto& id = landmarkModel(LandmarkKind::InverseDepth);
  Vec3 p(7, 7, 7);
  Eigen::VectorXd x(4);
  x << 0.6, 0.0, 0.8, 0.0;
  CHECK_FALSE(is.toEuclidean(x, &p));
  x(3) = 1e-12;  // 1e12 m away
  CHECK_FALSE(is.toEuclidean(x, &p));
  x(3) = -1e-12;
  CHECK_FALSE(is.toEuclidean(x, &p));
  CHECK_MATRIX_NEAR(p, Vec3(7, 7, 7), 0.0);  // untouched
  x(3) = 1e-8;  // 1e8 m away: still a point
  REQUIRE(is.toEuclidean(x, &p));
  CHECK_MATRIX_NEAR(p, Vec3(0.6e8, 0.0, 0.8e8), 1e-6);
  x << 0.0, 0.0, 0.0, 0.0;  // not a point at all
  CHECK_FALSE(is.toEuclidean(x, &p));
  x << std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 1.0;
  CHECK_FALSE(is.toEuclidean(x, &p));

  Eigen::VectorXd y(6);
  y << 1.0, 2.0, 3.0, 0.2, 0.1, 0.0;
  CHECK_FALSE(id.toEuclidean(y, &p));
  y(5) = 1e-11;
  CHECK_FALSE(id.toEuclidean(y, &p));
  y(5) = 1e-9;
  CHECK(id.toEuclidean(y, &p));
}

TEST_CASE("depth sign: what in front of the camera means for each parametrization",
          "[landmarks][unit]") {
  const Pinhole cam;
  const CameraPoseQ T{Vec3(1.0, 2.0, 0.5), lookingAlongX(Vec3::Zero())};  // looks along world +x
  const auto& is = landmarkModel(LandmarkKind::InverseScaling);
  const auto& id = landmarkModel(LandmarkKind::InverseDepth);
  const auto& xyz = landmarkModel(LandmarkKind::Xyz);
  LandmarkPrediction pred;
  Eigen::VectorXd x(4);
  x << 1.0, 0.1, 0.05, 0.0;  // direction +x at infinity: in front
  CHECK(is.predict(cam, T, x, &pred));
  CHECK(pred.depth > 0.0);
  x << -1.0, 0.1, 0.05, 0.0;  // direction -x at infinity: behind
  CHECK_FALSE(is.predict(cam, T, x, &pred));
  CHECK(pred.depth < 0.0);
  x << 1.0 + 0.2 * 1.0, 0.1 + 0.2 * 2.0, 0.05 + 0.2 * 0.5, 0.2;  // X' = w (r + 5 e_x): 5 m in front
  CHECK(is.predict(cam, T, x, &pred));
  x *= -1.0;  // the same Euclidean point with w < 0: still in front
  CHECK(is.predict(cam, T, x, &pred));
  CHECK(pred.depth > 0.0);
  x << 1.0 + 0.2 * 1.0, 0.1 + 0.2 * 2.0, 0.05 + 0.2 * 0.5, -0.2;  // ray forward, w < 0: behind
  CHECK_FALSE(is.predict(cam, T, x, &pred));
  x << 1.0, 0.1, 0.05, 1e-300;  // tiny positive w behaves like w = 0+
  CHECK(is.predict(cam, T, x, &pred));

  Eigen::VectorXd y(6);
  y << 1.0, 2.0, 0.5, 0.1, 0.05, 0.0;  // from the camera centre along ~+x, at infinity
  CHECK(id.predict(cam, T, y, &pred));
  y(3) += kPi;  // the opposite azimuth: behind
  CHECK_FALSE(id.predict(cam, T, y, &pred));
  y(5) = -0.1;  // ... but with rho < 0 the point x0 + m / rho is 10 m in front
  CHECK(id.predict(cam, T, y, &pred));
  CHECK(pred.depth > 0.0);

  CHECK(xyz.predict(cam, T, Vec3(3.0, 2.0, 0.5), &pred));
  CHECK_FALSE(xyz.predict(cam, T, Vec3(-3.0, 2.0, 0.5), &pred));
  CHECK(pred.depth == Approx(-4.0));
  // In the camera's plane z = 0 there is no pixel: false, depth 0.
  CHECK_FALSE(xyz.predict(cam, T, Vec3(1.0, 5.0, 0.5), &pred));
  CHECK(pred.depth == 0.0);
}

TEST_CASE("inverse depth direction is z-up spherical and the azimuth wraps at +-pi",
          "[landmarks][unit]") {
  CHECK_MATRIX_NEAR(inverseDepthDirection(0.0, 0.0), Vec3::UnitX(), 1e-15);
  CHECK_MATRIX_NEAR(inverseDepthDirection(kPi / 2, 0.0), Vec3::UnitY(), 1e-15);
  CHECK_MATRIX_NEAR(inverseDepthDirection(0.3, kPi / 2), Vec3::UnitZ(), 1e-15);
  CHECK_MATRIX_NEAR(inverseDepthDirection(kPi, 0.0), -Vec3::UnitX(), 1e-15);
  for (double theta : {0.0, 1.0, kPi, -kPi + 1e-9}) {
    for (double phi : {0.0, -0.7, 1.5}) {
      Eigen::Matrix<double, 3, 2> J;
      const Vec3 m = inverseDepthDirection(theta, phi, &J);
      CHECK(m.norm() == Approx(1.0).epsilon(1e-15));
      const Eigen::MatrixXd J_num = numericJacobian(
          [](const Eigen::Vector2d& a) { return inverseDepthDirection(a(0), a(1)); }, Eigen::Vector2d(theta, phi));
      CHECK_MATRIX_NEAR(J, J_num, 1e-9);
    }
  }
  // A camera looking along world -x: rays just left and right of the axis get theta near
  // +pi and -pi, and both re-project to their pixels.
  const Pinhole cam;
  const CameraPoseQ T{Vec3(3.0, -1.0, 0.2), lookingAlongX(Vec3(0.0, kPi, 0.0))};
  const auto& id = landmarkModel(LandmarkKind::InverseDepth);
  for (double du : {-1e-7, 1e-7, -3.0, 3.0}) {
    const Vec2 uv(cam.cx + du, cam.cy + 5.0);
    const LandmarkInit init = id.initialize(cam, T, uv, 1.0, LandmarkPrior{});
    INFO("du = " << du << ", theta = " << init.x(3));
    CHECK(std::abs(init.x(3)) > kPi - 0.01);
    const Vec3 a = quatToRotation(T.q_wc) * backProject(cam, uv);
    CHECK_MATRIX_NEAR(inverseDepthDirection(init.x(3), init.x(4)), a.normalized(), 1e-12);
    LandmarkPrediction pred;
    CHECK(id.predict(cam, T, init.x, &pred));
    CHECK_MATRIX_NEAR(pred.uv, uv, 1e-9);
    double tol = 0.0;
    const Eigen::MatrixXd J_cam_num = numericJacobianSteps(
        [&](const Vec7& c) { return initX(id, cam, camPose(c), uv, LandmarkPrior{}); }, camVector(T),
        camSteps(T), ParamMinus{LandmarkKind::InverseDepth}, 1e-7, &tol);
    CHECK_MATRIX_NEAR(init.J_x_cam, J_cam_num, tol);
  }
}

TEST_CASE("inverse depth is singular only for a vertical ray", "[landmarks][unit]") {
  // Identity quaternion: the optical axis is world +z, so the principal point looks straight
  // up; phi = pi/2, the azimuth is arbitrary and its Jacobian is not finite. One pixel away
  // the ray is 0.1 degree off vertical and everything is finite again.
  const Pinhole cam;
  const auto& id = landmarkModel(LandmarkKind::InverseDepth);
  const LandmarkInit up = id.initialize(cam, CameraPoseQ{}, Vec2(cam.cx, cam.cy), 1.0, LandmarkPrior{});
  CHECK(up.x(4) == Approx(kPi / 2));
  CHECK_MATRIX_NEAR(inverseDepthDirection(up.x(3), up.x(4)), Vec3::UnitZ(), 1e-15);
  CHECK_FALSE(up.J_x_noise.allFinite());
  const LandmarkInit near = id.initialize(cam, CameraPoseQ{}, Vec2(cam.cx + 1.0, cam.cy), 1.0, LandmarkPrior{});
  CHECK(near.J_x_noise.allFinite());
  CHECK(near.J_x_cam.allFinite());
  LandmarkPrediction pred;
  CHECK(id.predict(cam, CameraPoseQ{}, up.x, &pred));  // prediction itself is regular
  CHECK_MATRIX_NEAR(pred.uv, Vec2(cam.cx, cam.cy), 1e-9);
}

TEST_CASE("inverse depth linearity index follows Civera's L_d", "[landmarks][unit]") {
  // Anchor at the origin, ray along +x, 10 m (rho = 0.1), sigma_rho = 0.01: sigma_d = 1 m.
  Eigen::VectorXd x(6);
  x << 0.0, 0.0, 0.0, 0.0, 0.0, 0.1;
  // Seen from the anchor: d1 = 10, cos alpha = 1 -> L = 4 * 1 / 10 = 0.4.
  CHECK(inverseDepthLinearityIndex(x, 0.01, Vec3::Zero()) == Approx(0.4).epsilon(1e-14));
  // From (0, 1, 0): h = (10, -1, 0), d1 = sqrt(101), cos alpha = 10 / sqrt(101) -> 40 / 101.
  CHECK(inverseDepthLinearityIndex(x, 0.01, Vec3(0.0, 1.0, 0.0)) == Approx(40.0 / 101.0).epsilon(1e-14));
  // From (10, 10, 0), beside the point: cos alpha = 0, a perfectly linear depth.
  CHECK(inverseDepthLinearityIndex(x, 0.01, Vec3(10.0, 10.0, 0.0)) == Approx(0.0).margin(1e-15));
  // Parallax lowers the index; a smaller sigma_rho lowers it proportionally.
  double last = 1e9;
  for (double y : {0.0, 2.0, 5.0, 10.0, 20.0}) {
    const double L = inverseDepthLinearityIndex(x, 0.01, Vec3(0.0, y, 0.0));
    CHECK(L < last);
    last = L;
  }
  CHECK(last < kInverseDepthSwitchThreshold);
  CHECK(inverseDepthLinearityIndex(x, 0.001, Vec3(0.0, 1.0, 0.0)) ==
        Approx(0.1 * inverseDepthLinearityIndex(x, 0.01, Vec3(0.0, 1.0, 0.0))).epsilon(1e-14));
  // Azimuth and elevation of the ray enter through m: the same geometry rotated.
  Eigen::VectorXd y(6);
  y << 1.0, 2.0, 3.0, 0.7, -0.4, 0.1;
  const Vec3 m = inverseDepthDirection(0.7, -0.4);
  const Vec3 side = m.cross(Vec3::UnitZ()).normalized();
  CHECK(inverseDepthLinearityIndex(y, 0.01, Vec3(1.0, 2.0, 3.0) + side) == Approx(40.0 / 101.0).epsilon(1e-12));
  // At infinity the index is infinite: never switch.
  x(5) = 0.0;
  CHECK(std::isinf(inverseDepthLinearityIndex(x, 0.01, Vec3(0.0, 1.0, 0.0))));
}

TEST_CASE("anchored inverse scaling converts to the world form with the same point and pixel",
          "[landmarks][jacobian]") {
  const Pinhole cam;
  const auto& ais = landmarkModel(LandmarkKind::AnchoredInverseScaling);
  const auto& is = landmarkModel(LandmarkKind::InverseScaling);
  const CameraPoseQ T_view{Vec3(1.2, -0.7, 1.5), lookingAlongX(Vec3(0.03, -0.05, 0.1))};
  for (const NamedPose& pose : testPoses()) {
    for (double w : {0.5, -0.3, 0.0, 2.0}) {
      INFO("anchor " << pose.name << ", w " << w);
      Eigen::VectorXd x(7);
      x << pose.T.r_wc, 3.0, -0.4, 0.6, w;  // a ray along ~+x from the anchor
      Eigen::Matrix<double, 4, 7> J;
      const Eigen::Vector4d y = anchoredToInverseScaling(x, &J);
      CHECK(y(3) == w);
      // The same pixel from another camera (w = 0 too: a direction is a direction).
      LandmarkPrediction a, b;
      const bool fa = ais.predict(cam, T_view, x, &a), fb = is.predict(cam, T_view, y, &b);
      CHECK(fa == fb);
      if (fa) CHECK_MATRIX_NEAR(a.uv, b.uv, 1e-9 * std::max(1.0, pose.T.r_wc.norm()));
      if (w != 0.0) {
        Vec3 p, q;
        REQUIRE(ais.toEuclidean(x, &p));
        REQUIRE(is.toEuclidean(y, &q));
        CHECK_MATRIX_NEAR(p, q, 1e-12 * std::max(1.0, p.norm()));
      }
      const Eigen::VectorXd steps = Eigen::VectorXd::Constant(7, 1e-6 * std::max(1.0, pose.T.r_wc.norm()));
      double tol = 0.0;
      const Eigen::MatrixXd J_num = numericJacobianSteps(
          [](const Eigen::VectorXd& v) { return Eigen::VectorXd(anchoredToInverseScaling(v)); }, x, steps,
          EuclideanMinus{}, 1e-7, &tol);
      CHECK_MATRIX_NEAR(J, J_num, tol);
    }
  }
}

TEST_CASE("anchored inverse scaling linearity index is that of the equivalent inverse depth point",
          "[landmarks][unit]") {
  // Anchor a, direction m, distance 1 / rho: inverse depth [a, theta, phi, rho] and anchored
  // [a, s m, s rho] for any scale s > 0 are the same point with the same sigma of the
  // inverse distance once sigma_w = s sigma_rho.
  const Vec3 a(0.5, -1.0, 0.3);
  const double theta = 0.4, phi = -0.2, rho = 0.15, sigma_rho = 0.01;
  Eigen::VectorXd x_id(6);
  x_id << a, theta, phi, rho;
  const Vec3 m = inverseDepthDirection(theta, phi);
  for (double s : {1.0, 3.7, 0.02}) {
    Eigen::VectorXd x(7);
    x << a, s * m, s * rho;
    for (const Vec3& r_wc : {a, Vec3(2.0, 1.0, 0.0), Vec3(-3.0, 4.0, 1.0)}) {
      INFO("scale " << s << ", camera " << r_wc.transpose());
      CHECK(anchoredLinearityIndex(x, s * sigma_rho, r_wc) ==
            Approx(inverseDepthLinearityIndex(x_id, sigma_rho, r_wc)).epsilon(1e-12));
    }
  }
  Eigen::VectorXd x(7);
  x << a, m, 0.0;
  CHECK(std::isinf(anchoredLinearityIndex(x, 0.01, Vec3::Zero())));  // at infinity
}
