// Tests of slam/bot: the Jacobians of the bearing-only tracker's prediction, pixel and world
// form against central differences (ordinary points and w = 0, w < 0, tiny w, rotations near
// and at pi, tiny and long steps), the ego-motion, exact noise-free propagation of a true
// target, the undelayed initialisation, the EKF update against the textbook formula, two
// Monte Carlo consistency tests (known camera, noisy ego-motion) and the tracker bank's rules.
#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "slam/bot/bearing_only_tracker.hpp"
#include "slam/bot/tracker_bank.hpp"
#include "slam/ekf/ekf_update.hpp"
#include "slam/geometry/numeric_diff.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;

namespace {

const double kPi = std::acos(-1.0);

Vec7 botState(const Vec3& X, double w, const Vec3& v) {
  Vec7 x;
  x << X, w, v;
  return x;
}

// Central differences with one step per input component (Euclidean input and output), and
// a tolerance per column: rel times the column's largest entry (at least 1) plus the
// rounding of the outputs, about 1e-14 |y| / h. Per column, because at tiny w the w column
// is many orders of magnitude larger than the others.
struct NumericJacobian {
  Eigen::MatrixXd J;
  Eigen::VectorXd tol;
};

template <class F, class X>
NumericJacobian numericWithSteps(F f, const X& x, const Eigen::VectorXd& steps, double rel = 1e-7) {
  const Eigen::VectorXd y0 = f(x);
  NumericJacobian out{Eigen::MatrixXd(y0.size(), x.size()), Eigen::VectorXd(x.size())};
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    X xp = x, xm = x;
    xp(i) += steps(i);
    xm(i) -= steps(i);
    out.J.col(i) = (Eigen::VectorXd(f(xp)) - Eigen::VectorXd(f(xm))) / (2.0 * steps(i));
    out.tol(i) = rel * std::max(1.0, out.J.col(i).cwiseAbs().maxCoeff()) +
                 1e-14 * std::max(1.0, y0.cwiseAbs().maxCoeff()) / steps(i);
  }
  return out;
}

// Checks the analytic Jacobian column by column against a numeric one.
#define CHECK_COLUMNS_NEAR(J_analytic, num)                                  \
  for (Eigen::Index col_ = 0; col_ < (num).J.cols(); ++col_) {              \
    INFO("column " << col_);                                                \
    CHECK_MATRIX_NEAR((J_analytic).col(col_), (num).J.col(col_), (num).tol(col_)); \
  }

// Steps for the state: 1e-6 relative on every entry. For the world form, which divides by
// w, the step on a small w is 1e-6 |w| so that the second-order term stays small; the
// prediction and the pixel are affine in w, so there it stays 1e-6 (a step of 1e-15 would
// drown in rounding).
Eigen::VectorXd stateSteps(const Vec7& x, bool relative_w = false) {
  Eigen::VectorXd h(7);
  for (int i = 0; i < 7; ++i) h(i) = 1e-6 * std::max(1.0, std::abs(x(i)));
  const double w = std::abs(x(BotStateIndex::w));
  if (relative_w && w > 0.0 && w < 1.0) h(BotStateIndex::w) = 1e-6 * w;
  return h;
}

// The documented ego-motion perturbation: (R Exp(dtheta), T + dT), tau = [dT ; dtheta].
EgoMotion egoPlus(const EgoMotion& m, const Eigen::VectorXd& tau) {
  EgoMotion out = m;
  out.T = m.T + tau.head<3>();
  out.R = m.R * so3Exp(tau.tail<3>());
  return out;
}

struct NamedState {
  std::string name;
  Vec7 x;
};

std::vector<NamedState> testStates() {
  return {
      {"ordinary", botState(Vec3(0.3, -0.2, 1.0), 0.25, Vec3(0.5, -0.1, 0.3))},
      {"w = 0 (direction)", botState(Vec3(-0.4, 0.1, 1.0), 0.0, Vec3(-1.0, 0.2, 0.7))},
      {"w < 0", botState(Vec3(0.2, 0.3, -0.8), -0.4, Vec3(0.1, 0.9, -0.3))},
      {"tiny w", botState(Vec3(0.1, -0.6, 1.0), 1e-9, Vec3(0.3, 0.3, -0.2))},
      {"large w, off axis", botState(Vec3(1.7, 1.2, 1.0), 5.0, Vec3(-2.0, 0.0, 1.5))},
  };
}

struct NamedEgo {
  std::string name;
  EgoMotion m;
};

EgoMotion ego(const Vec3& theta, const Vec3& T, double dt) {
  EgoMotion m;
  m.R = so3Exp(theta);
  m.T = T;
  m.dt = dt;
  return m;
}

std::vector<NamedEgo> testEgoMotions() {
  const Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  return {
      {"identity, dt 0.05", ego(Vec3::Zero(), Vec3::Zero(), 0.05)},
      {"ordinary, dt 0.05", ego(Vec3(0.02, -0.05, 0.01), Vec3(0.1, -0.02, 0.03), 0.05)},
      {"tiny dt", ego(Vec3(1e-5, 2e-5, -1e-5), Vec3(1e-4, 0.0, -2e-4), 1e-4)},
      {"long dt", ego(Vec3(0.4, 0.9, -0.3), Vec3(-3.0, 1.0, 5.0), 10.0)},
      {"rotation pi - 1e-7", ego((kPi - 1e-7) * axis, Vec3(0.2, 0.5, -0.1), 0.1)},
      {"rotation exactly pi", ego(kPi * Vec3::UnitY(), Vec3(0.0, 0.1, 2.0), 0.1)},
  };
}

struct NamedPose {
  std::string name;
  SE3 T;
};

SE3 pose(const Vec3& theta, const Vec3& t) {
  SE3 T;
  T.R = so3Exp(theta);
  T.t = t;
  return T;
}

std::vector<NamedPose> testPoses() {
  return {
      {"identity", SE3::Identity()},
      {"ordinary", pose(Vec3(0.3, -1.1, 0.4), Vec3(1.2, -0.7, 1.5))},
      {"rotation exactly pi", pose(kPi * Vec3(1.0, 1.0, 0.0).normalized(), Vec3(-2.0, 0.3, 1.0))},
      {"rotation pi - 1e-7, far away", pose((kPi - 1e-7) * Vec3(0.2, 0.1, -0.9).normalized(), Vec3(2000.0, -1500.0, 30.0))},
  };
}

// A camera on a horizontal circle of radius rho about c, at angle phi, looking at c
// (camera z towards c, camera x = z x world up, camera y down).
SE3 circlingPose(const Vec3& c, double rho, double phi) {
  SE3 T;
  T.t = c + rho * Vec3(std::cos(phi), std::sin(phi), 0.0);
  const Vec3 z = (c - T.t).normalized();
  const Vec3 x = z.cross(Vec3::UnitZ()).normalized();
  T.R.col(0) = x;
  T.R.col(1) = z.cross(x);
  T.R.col(2) = z;
  return T;
}

// The tracker state of a true target (p_w, v_w) seen from T_wc, with homogeneous scale w.
Vec7 stateFromTruth(const SE3& T_wc, const Vec3& p_w, const Vec3& v_w, double w) {
  const Vec3 p_c = T_wc.R.transpose() * (p_w - T_wc.t);
  return botState(w * p_c, w, w * (T_wc.R.transpose() * v_w));  // u = w v
}

// Two-sided interval of the mean of `runs` chi-square(dof) values at the given confidence.
struct MeanBand {
  double lower, upper;
};
MeanBand chiSquareMeanBand(int dof, int runs, double confidence) {
  const boost::math::chi_squared chi2(static_cast<double>(dof * runs));
  return {boost::math::quantile(chi2, 0.5 * (1.0 - confidence)) / runs,
          boost::math::quantile(chi2, 0.5 * (1.0 + confidence)) / runs};
}

double neesOf(const Eigen::VectorXd& e, const Eigen::MatrixXd& P) {
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  REQUIRE(llt.info() == Eigen::Success);
  return e.dot(llt.solve(e));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Jacobians

TEST_CASE("botPredict J_x, J_m and J_a match central differences", "[bot][jacobian]") {
  const Vec3 accels[] = {Vec3::Zero(), Vec3(0.3, -0.2, 0.5)};
  for (const NamedState& s : testStates()) {
    for (const NamedEgo& e : testEgoMotions()) {
      for (const Vec3& a : accels) {
        INFO("state " << s.name << ", ego-motion " << e.name << ", a " << a.transpose());
        Mat7 J_x;
        Eigen::Matrix<double, 7, 6> J_m;
        Eigen::Matrix<double, 7, 3> J_a;
        const Vec7 y = botPredict(s.x, e.m, a, &J_x, &J_m, &J_a);
        CHECK_MATRIX_NEAR(y, botPredict(s.x, e.m, a), 0.0);  // Jacobians do not change the value

        const NumericJacobian J_x_num =
            numericWithSteps([&](const Vec7& x) { return botPredict(x, e.m, a); }, s.x, stateSteps(s.x));
        CHECK_COLUMNS_NEAR(J_x, J_x_num);

        const NumericJacobian J_a_num = numericWithSteps([&](const Vec3& aa) { return botPredict(s.x, e.m, aa); }, a,
                                                         Eigen::VectorXd::Constant(3, 1e-6));
        CHECK_COLUMNS_NEAR(J_a, J_a_num);

        // The ego-motion perturbed as documented, (R Exp(dtheta), T + dT).
        const double h = 1e-6;
        const Eigen::MatrixXd J_m_num = numericJacobian([&](const EgoMotion& mm) { return botPredict(s.x, mm, a); },
                                                        e.m, 6, egoPlus, EuclideanMinus{}, h);
        const double rounding = 1e-14 * std::max(1.0, y.cwiseAbs().maxCoeff()) / h;
        CHECK_MATRIX_NEAR(J_m, J_m_num, 1e-7 * std::max(1.0, J_m_num.cwiseAbs().maxCoeff()) + rounding);
      }
    }
  }
}

TEST_CASE("botPredict equals the model equations", "[bot][unit]") {
  const Vec7 x = testStates()[0].x;
  const EgoMotion m = testEgoMotions()[1].m;
  const Vec3 a(0.3, -0.2, 0.5);
  const Vec3 X = x.head<3>(), u = x.tail<3>();
  const double w = x(3), dt = m.dt;
  const Vec7 y = botPredict(x, m, a);
  CHECK_MATRIX_NEAR(y.head<3>(), m.R * (X + u * dt + w * a * dt * dt / 2.0) + w * m.T, 1e-15);
  CHECK(y(3) == w);
  CHECK_MATRIX_NEAR(y.tail<3>(), m.R * (u + w * a * dt), 1e-15);
}

TEST_CASE("botMeasure J_uv_x matches central differences and is zero on w and v", "[bot][jacobian]") {
  const Pinhole cam;
  std::vector<NamedState> states = testStates();
  // Near the image corners, in front with w > 0 and with w < 0.
  states.push_back({"image corner", botState(backProject(cam, Vec2(-0.5, -0.5)), 0.3, Vec3(0.1, 0.2, 0.3))});
  states.push_back({"far corner, w < 0", botState(-2.0 * backProject(cam, Vec2(639.5, 479.5)), -0.7, Vec3::Zero())});
  for (const NamedState& s : states) {
    INFO("state " << s.name);
    Vec2 uv;
    Eigen::Matrix<double, 2, 7> J;
    REQUIRE(botMeasure(cam, s.x, &uv, &J));
    CHECK_MATRIX_NEAR(uv, project(cam, Vec3(s.x.head<3>())), 1e-12);
    // The pixel is defined only in front of the camera, which depends on the sign of w, so
    // the step on w must not cross 0: at most |w| / 2, and at w = 0 the w column is taken
    // one-sided (w = +h) instead.
    Eigen::VectorXd steps = stateSteps(s.x);
    const double w = s.x(3);
    if (w != 0.0) steps(3) = std::min(steps(3), 0.5 * std::abs(w));
    auto pixel = [&](Vec7 x) {
      if (w == 0.0) x(3) = std::abs(x(3));  // w = 0: only the side w >= 0 is in front
      Vec2 u;
      REQUIRE(botMeasure(cam, x, &u));
      return u;
    };
    if (w == 0.0) {
      Vec7 xp = s.x;
      xp(3) = 1e-6;
      CHECK_MATRIX_NEAR((pixel(xp) - uv) / 1e-6, J.col(3), 1e-9);
    }
    const NumericJacobian J_num = numericWithSteps(pixel, s.x, steps);
    CHECK_COLUMNS_NEAR(J, J_num);
    CHECK(J.rightCols<4>().isZero(0.0));
  }
}

TEST_CASE("botMeasure in front of the camera means sign(w) Z' > 0", "[bot][unit]") {
  const Pinhole cam;
  Vec2 uv;
  CHECK(botMeasure(cam, botState(Vec3(0.1, 0.1, 1.0), 0.5, Vec3::Zero()), &uv));
  CHECK(botMeasure(cam, botState(Vec3(0.1, 0.1, 1.0), 0.0, Vec3::Zero()), &uv));   // direction, in front
  CHECK(botMeasure(cam, botState(Vec3(0.1, 0.1, -1.0), -0.5, Vec3::Zero()), &uv)); // p_c = X'/w in front
  CHECK_FALSE(botMeasure(cam, botState(Vec3(0.1, 0.1, -1.0), 0.5, Vec3::Zero()), &uv));
  CHECK_FALSE(botMeasure(cam, botState(Vec3(0.1, 0.1, 1.0), -0.5, Vec3::Zero()), &uv));
  CHECK_FALSE(botMeasure(cam, botState(Vec3(0.1, 0.1, -1.0), 0.0, Vec3::Zero()), &uv));
  CHECK_FALSE(botMeasure(cam, botState(Vec3(0.1, 0.1, 0.0), 0.5, Vec3::Zero()), &uv)); // in the focal plane
  // The pixel does not depend on the homogeneous scale, whatever its sign.
  Vec2 a, b;
  REQUIRE(botMeasure(cam, botState(Vec3(0.3, -0.2, 1.0), 0.5, Vec3::Zero()), &a));
  REQUIRE(botMeasure(cam, botState(Vec3(-0.6, 0.4, -2.0), -1.0, Vec3::Zero()), &b));
  CHECK_MATRIX_NEAR(a, b, 1e-12);
}

TEST_CASE("botToWorld J_y_x and J_y_pose match central differences", "[bot][jacobian]") {
  std::vector<NamedState> states = testStates();
  states.erase(states.begin() + 1);  // w = 0 has no world point (tested below)
  states.push_back({"tiny w = 1e-6", botState(Vec3(0.1, -0.6, 1.0), 1e-6, Vec3(0.3, 0.3, -0.2))});
  for (const NamedState& s : states) {
    for (const NamedPose& p : testPoses()) {
      INFO("state " << s.name << ", pose " << p.name);
      Vec6 y;
      Eigen::Matrix<double, 6, 7> J_y_x;
      Mat6 J_y_pose;
      REQUIRE(botToWorld(s.x, p.T, &y, &J_y_x, &J_y_pose));
      const Vec3 X = s.x.head<3>();
      CHECK_MATRIX_NEAR(y.head<3>(), p.T.t + p.T.R * X / s.x(3), 1e-12 * std::max(1.0, y.cwiseAbs().maxCoeff()));
      CHECK_MATRIX_NEAR(y.tail<3>(), p.T.R * s.x.tail<3>() / s.x(3), 1e-12 * std::max(1.0, y.cwiseAbs().maxCoeff()));

      auto world = [](const Vec7& x, const SE3& T) {
        Vec6 out;
        botToWorld(x, T, &out);
        return out;
      };
      const NumericJacobian J_x_num =
          numericWithSteps([&](const Vec7& x) { return world(x, p.T); }, s.x, stateSteps(s.x, true));
      CHECK_COLUMNS_NEAR(J_y_x, J_x_num);

      // The pose perturbation of se3.hpp, applied by posePlus: (R Exp(dtheta), t + dp).
      const double h = 1e-6;
      const Eigen::MatrixXd J_pose_num = numericJacobianPose([&](const SE3& T) { return world(s.x, T); }, p.T,
                                                             EuclideanMinus{}, h);
      const double rounding = 1e-14 * std::max(1.0, y.cwiseAbs().maxCoeff()) / h;
      CHECK_MATRIX_NEAR(J_y_pose, J_pose_num, 1e-7 * std::max(1.0, J_pose_num.cwiseAbs().maxCoeff()) + rounding);
    }
  }
}

TEST_CASE("botToWorld refuses points at or near infinity", "[bot][unit]") {
  Vec6 y = Vec6::Constant(7.0);
  CHECK_FALSE(botToWorld(botState(Vec3(0.2, 0.1, 1.0), 0.0, Vec3::Zero()), SE3::Identity(), &y));
  CHECK_FALSE(botToWorld(botState(Vec3(0.2, 0.1, 1.0), 1e-11, Vec3::Zero()), SE3::Identity(), &y));
  CHECK_FALSE(botToWorld(botState(Vec3(0.2, 0.1, 1.0), -1e-11, Vec3::Zero()), SE3::Identity(), &y));
  CHECK_FALSE(botToWorld(botState(Vec3(0.2, NAN, 1.0), 0.5, Vec3::Zero()), SE3::Identity(), &y));
  CHECK(y == Vec6::Constant(7.0));  // left untouched
  CHECK(botToWorld(botState(Vec3(0.2, 0.1, 1.0), 1e-9, Vec3::Zero()), SE3::Identity(), &y));
}

// ---------------------------------------------------------------------------------------------
// Ego-motion and noise-free propagation

TEST_CASE("egoMotionBetween's Jacobians w.r.t. the two poses match central differences", "[bot][jacobian]") {
  // tau(da, db) = the ego-motion perturbation that takes egoMotionBetween(a, b) to
  // egoMotionBetween(a (+) da, b (+) db): [T' - T ; Log(R^T R')].
  const std::vector<NamedPose> poses = testPoses();
  for (const NamedPose& a : poses) {
    for (const NamedPose& b : poses) {
      INFO("from " << a.name << " to " << b.name);
      Mat6 J_a, J_b;
      const EgoMotion m = egoMotionBetween(a.T, b.T, 0.04, &J_a, &J_b);
      auto tau = [&](const Eigen::VectorXd& d) {
        const EgoMotion p = egoMotionBetween(posePlus(a.T, d.head<6>()), posePlus(b.T, d.tail<6>()), 0.04);
        Eigen::VectorXd out(6);
        out << p.T - m.T, so3Log(m.R.transpose() * p.R);
        return out;
      };
      Eigen::VectorXd steps(12);
      for (int i = 0; i < 12; ++i) steps(i) = 1e-6;
      const NumericJacobian num = numericWithSteps(tau, Eigen::VectorXd::Zero(12).eval(), steps, 1e-6);
      Eigen::Matrix<double, 6, 12> J;
      J << J_a, J_b;
      CHECK_COLUMNS_NEAR(J, num);
      // Nothing else in the ego-motion changes.
      CHECK(m.cov.isZero(0.0));
    }
  }
}

TEST_CASE("egoMotionBetween moves a static point's camera coordinates by p_b = R p_a + T", "[bot][unit]") {
  const std::vector<NamedPose> poses = testPoses();
  const Vec3 points_w[] = {Vec3(1.0, 2.0, 3.0), Vec3(-4.0, 0.5, 0.0), Vec3(2001.0, -1499.0, 28.0)};
  for (const NamedPose& a : poses) {
    for (const NamedPose& b : poses) {
      INFO("from " << a.name << " to " << b.name);
      const EgoMotion m = egoMotionBetween(a.T, b.T, 0.04);
      CHECK(m.dt == 0.04);
      CHECK(m.cov.isZero(0.0));
      CHECK_MATRIX_NEAR(m.R.transpose() * m.R, Mat3::Identity(), 1e-12);
      for (const Vec3& p_w : points_w) {
        const Vec3 p_a = a.T.R.transpose() * (p_w - a.T.t);
        const Vec3 p_b = b.T.R.transpose() * (p_w - b.T.t);
        CHECK_MATRIX_NEAR(m.R * p_a + m.T, p_b, 1e-12 * std::max(1.0, p_w.norm() + a.T.t.norm() + b.T.t.norm()));
      }
    }
  }
}

TEST_CASE("noise-free prediction follows a true constant-velocity target exactly", "[bot][unit]") {
  // Camera circling a point while looking at it (it turns by omega dt each frame), and a
  // second camera that also translates along z and spins about its optical axis.
  const double dt = 0.05;
  auto circling = [](int k) { return circlingPose(Vec3(0.0, 0.0, 1.0), 3.0, -kPi / 2 + 0.6 * 0.05 * k); };
  auto spinning = [](int k) {
    SE3 T = circlingPose(Vec3(0.0, 0.0, 1.0), 3.0, -kPi / 2 + 1.5 * 0.05 * k);
    T.R = T.R * rotZ(0.9 * 0.05 * k);
    T.t += Vec3(0.0, 0.0, 0.3 * 0.05 * k);
    return T;
  };
  struct Case {
    const char* name;
    SE3 (*pose)(int);
  };
  const Case cases[] = {{"circling", +circling}, {"circling and spinning", +spinning}};
  for (const Case& c : cases) {
    INFO(c.name);
    Vec3 p_w(0.2, -0.4, 1.1);
    const Vec3 v_w(0.7, 0.3, -0.2);
    // Start from an arbitrary homogeneous scale: only X'/w is the point.
    Vec7 x = stateFromTruth(c.pose(0), p_w, v_w, 0.7);
    for (int k = 1; k <= 40; ++k) {
      p_w += v_w * dt;
      x = botPredict(x, egoMotionBetween(c.pose(k - 1), c.pose(k), dt), Vec3::Zero());
      const Vec7 truth = stateFromTruth(c.pose(k), p_w, v_w, 1.0);
      INFO("frame " << k);
      CHECK(x(3) == 0.7);
      CHECK_MATRIX_NEAR(x.head<3>() / x(3), truth.head<3>(), 1e-11);
      CHECK_MATRIX_NEAR(x.tail<3>() / x(3), truth.tail<3>(), 1e-12);
    }
  }
}

TEST_CASE("prediction with a known constant acceleration integrates it exactly", "[bot][unit]") {
  // The model's a is constant over a step: p += v dt + a dt^2 / 2, v += a dt, exactly.
  const double dt = 0.1;
  auto poseAt = [](int k) { return circlingPose(Vec3(1.0, 2.0, 0.5), 4.0, 0.3 + 0.8 * 0.1 * k); };
  Vec3 p_w(1.3, 2.2, 0.4), v_w(-0.5, 0.8, 0.1);
  const Vec3 a_w(0.2, -0.3, 0.4);
  Vec7 x = stateFromTruth(poseAt(0), p_w, v_w, 0.25);
  for (int k = 1; k <= 20; ++k) {
    p_w += v_w * dt + a_w * (dt * dt / 2.0);
    v_w += a_w * dt;
    // The acceleration is written in the frame-k camera coordinates, like v.
    const Vec3 a_c = poseAt(k - 1).R.transpose() * a_w;
    x = botPredict(x, egoMotionBetween(poseAt(k - 1), poseAt(k), dt), a_c);
    const Vec7 truth = stateFromTruth(poseAt(k), p_w, v_w, 1.0);
    CHECK_MATRIX_NEAR(x.head<3>() / x(3), truth.head<3>(), 1e-11);
    CHECK_MATRIX_NEAR(x.tail<3>() / x(3), truth.tail<3>(), 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------
// Initialisation, predict and update of one tracker

TEST_CASE("a new tracker predicts its own pixel for any prior and 1/w is the optical-axis depth", "[bot][unit]") {
  const Pinhole cam;
  const Vec2 pixels[] = {Vec2(cam.cx, cam.cy), Vec2(100.3, 400.7), Vec2(-0.5, -0.5), Vec2(639.5, 479.5)};
  const double inverse_depths[] = {0.25, 3.0, 1e-12, 0.0, -0.3};
  const Vec3 velocities[] = {Vec3::Zero(), Vec3(1.0, -2.0, 0.5)};
  for (const Vec2& uv : pixels) {
    for (double w0 : inverse_depths) {
      for (const Vec3& v0 : velocities) {
        INFO("uv " << uv.transpose() << ", w0 " << w0 << ", v0 " << v0.transpose());
        BotOptions opt;
        opt.inverse_depth_mean = w0;
        const BearingOnlyTracker t(cam, opt, uv, 1.5, v0);
        Vec2 h;
        if (w0 < 0.0) {
          // A negative prior puts the point behind the camera: no pixel.
          CHECK_FALSE(botMeasure(cam, t.x(), &h));
          continue;
        }
        REQUIRE(botMeasure(cam, t.x(), &h));
        CHECK_MATRIX_NEAR(h, uv, 1e-12);
        CHECK(t.x()(3) == w0);
        CHECK(t.x()(2) == 1.0);  // Z' = 1, so p_c = X'/w has z = 1/w
        CHECK_MATRIX_NEAR(t.x().tail<3>(), w0 * v0, 0.0);  // u = w v
        if (w0 > 1e-6) CHECK(std::abs((t.x().head<3>() / w0).z() - 1.0 / w0) <= 1e-12 / w0);
        CHECK(t.healthy());
      }
    }
  }
}

TEST_CASE("the initial covariance is the pixel noise on the ray, the inverse depth and the velocity priors",
          "[bot][unit]") {
  Pinhole cam;
  cam.fx = 400;
  cam.fy = 520;
  BotOptions opt;
  opt.inverse_depth_sigma = 0.2;
  opt.sigma_velocity = 0.7;
  const BearingOnlyTracker t(cam, opt, Vec2(100, 200), 2.0);
  Mat7 expected = Mat7::Zero();
  expected(0, 0) = 4.0 / (400.0 * 400.0);
  expected(1, 1) = 4.0 / (520.0 * 520.0);
  expected(3, 3) = 0.04;
  // u = w v, v0 = 0: var(u_i) = w0^2 sv^2 + sw^2 sv^2 (w0 the default 0.25), no cross term.
  expected.block<3, 3>(4, 4) = (0.0625 * 0.49 + 0.04 * 0.49) * Mat3::Identity();
  CHECK_MATRIX_NEAR(t.P(), expected, 1e-15);
  // With v0 != 0 the product adds sw^2 v0 v0^T and cov(u, w) = sw^2 v0.
  const Vec3 v0(0.3, -0.5, 0.1);
  const BearingOnlyTracker t2(cam, opt, Vec2(100, 200), 2.0, v0);
  const Mat3 P_uu = (0.0625 * 0.49 + 0.04 * 0.49) * Mat3::Identity() + 0.04 * v0 * v0.transpose();
  const Mat3 P_uu_got = t2.P().block<3, 3>(4, 4);
  const Vec3 P_uw = 0.04 * v0, P_uw_got = t2.P().block<3, 1>(4, 3);
  CHECK_MATRIX_NEAR(P_uu_got, P_uu, 1e-15);
  CHECK_MATRIX_NEAR(P_uw_got, P_uw, 1e-15);
}

TEST_CASE("predict propagates P with the process noise and the ego-motion covariance", "[bot][unit]") {
  const Pinhole cam;
  BotOptions opt;
  opt.sigma_acc = 0.3;
  Mat7 P0 = Mat7::Identity() * 0.01;
  P0(0, 4) = P0(4, 0) = 0.003;
  P0(3, 3) = 0.02;
  const Vec7 x0 = testStates()[0].x;
  EgoMotion m = testEgoMotions()[1].m;
  Mat6 C = Mat6::Zero();
  C.diagonal() << 1e-4, 2e-4, 1e-4, 3e-5, 1e-5, 2e-5;
  C(0, 4) = C(4, 0) = 5e-6;
  m.cov = C;
  Mat7 J_x;
  Eigen::Matrix<double, 7, 6> J_m;
  Eigen::Matrix<double, 7, 3> J_a;
  const Vec7 x1 = botPredict(x0, m, Vec3::Zero(), &J_x, &J_m, &J_a);
  BearingOnlyTracker t(cam, opt, x0, P0);
  t.predict(m);
  // The acceleration enters scaled by w: its noise uses E[w^2] = w^2 + P_ww (J_a = w G).
  const double w = x0(3);
  REQUIRE(w != 0.0);
  const Mat7 expected = J_x * P0 * J_x.transpose() + 0.09 * ((w * w + 0.02) / (w * w)) * J_a * J_a.transpose() +
                        J_m * C * J_m.transpose();
  CHECK_MATRIX_NEAR(t.x(), x1, 0.0);
  CHECK_MATRIX_NEAR(t.P(), expected, 1e-15);
  CHECK(t.P() == t.P().transpose());
  CHECK(t.healthy());
}

TEST_CASE("update equals the textbook Kalman update and keeps P symmetric", "[bot][unit]") {
  const Pinhole cam;
  BotOptions opt;
  const Vec7 x0 = botState(Vec3(0.1, -0.05, 1.0), 0.3, Vec3(0.2, 0.0, -0.1));
  Mat7 P0 = Mat7::Zero();
  P0.diagonal() << 1e-4, 2e-4, 3e-5, 0.01, 0.2, 0.3, 0.25;
  P0(0, 3) = P0(3, 0) = 1e-4;
  P0(1, 5) = P0(5, 1) = 2e-3;
  P0(2, 6) = P0(6, 2) = -1e-3;
  BearingOnlyTracker t(cam, opt, x0, P0);
  Vec2 h;
  Eigen::Matrix<double, 2, 7> H;
  REQUIRE(botMeasure(cam, x0, &h, &H));
  const Vec2 z = h + Vec2(3.0, -2.0);
  const double sigma = 1.5;
  const BearingOnlyTracker::UpdateResult r = t.update(z, sigma);
  REQUIRE(r.in_front);
  REQUIRE(r.ok);
  REQUIRE(r.accepted);
  // Reference: dense solve of S, K = P H^T S^-1, P+ = P - K S K^T.
  const Eigen::Matrix2d S = H * P0 * H.transpose() + sigma * sigma * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 7, 2> K = P0 * H.transpose() * S.partialPivLu().solve(Eigen::Matrix2d::Identity());
  const Vec2 nu = z - h;
  CHECK(r.chi2 == Approx(nu.dot(S.partialPivLu().solve(nu))).epsilon(1e-12));
  CHECK_MATRIX_NEAR(t.x(), x0 + K * nu, 1e-12);
  CHECK_MATRIX_NEAR(t.P(), P0 - K * S * K.transpose(), 1e-12);
  CHECK(t.P() == t.P().transpose());
  CHECK(t.healthy());
}

TEST_CASE("update gates an outlier, refuses a point behind the camera and a non-PSD covariance", "[bot][unit]") {
  const Pinhole cam;
  BotOptions opt;  // gate_probability 0.999: threshold -2 ln(0.001) = 13.8
  const BearingOnlyTracker fresh(cam, opt, Vec2(300, 200), 1.0);
  Vec2 h;
  REQUIRE(botMeasure(cam, fresh.x(), &h));
  SECTION("a pixel 5 sigma_S away is gated, 2 sigma is not") {
    // Fresh tracker: S = 2 sigma^2 I (pixel noise twice), so an offset d gives chi2 = d^2 / 2.
    BearingOnlyTracker t = fresh;
    const BearingOnlyTracker::UpdateResult far = t.update(h + Vec2(0.0, 5.3), 1.0);
    CHECK(far.in_front);
    CHECK(far.ok);
    CHECK_FALSE(far.accepted);
    CHECK(far.chi2 == Approx(5.3 * 5.3 / 2.0).epsilon(1e-9));
    CHECK(far.chi2 > chiSquare2Quantile(0.999));
    CHECK(t.x() == fresh.x());
    CHECK(t.P() == fresh.P());
    const BearingOnlyTracker::UpdateResult near = t.update(h + Vec2(2.0, 0.0), 1.0);
    CHECK(near.accepted);
    CHECK(near.chi2 == Approx(2.0).epsilon(1e-9));
  }
  SECTION("behind the camera nothing is applied") {
    BearingOnlyTracker t = fresh;
    t.predict(ego(kPi * Vec3::UnitY(), Vec3::Zero(), 0.05));  // turn around
    const Vec7 x = t.x();
    const Mat7 P = t.P();
    const BearingOnlyTracker::UpdateResult r = t.update(h, 1.0);
    CHECK_FALSE(r.in_front);
    CHECK_FALSE(r.accepted);
    CHECK(t.x() == x);
    CHECK(t.P() == P);
  }
  SECTION("an S that is not positive definite is reported") {
    Mat7 P = Mat7::Zero();
    P(0, 0) = -1.0;  // broken on purpose
    BearingOnlyTracker t(cam, opt, fresh.x(), P);
    CHECK_FALSE(t.healthy());
    const BearingOnlyTracker::UpdateResult r = t.update(h, 1e-3);
    CHECK_FALSE(r.ok);
    CHECK_FALSE(r.accepted);
  }
}

TEST_CASE("healthy finds non-finite states and covariances and negative variances", "[bot][unit]") {
  const Pinhole cam;
  const BotOptions opt;
  const Vec7 x = testStates()[0].x;
  CHECK(BearingOnlyTracker(cam, opt, x, Mat7::Identity()).healthy());
  Mat7 P = Mat7::Identity();
  P(2, 2) = NAN;
  CHECK_FALSE(BearingOnlyTracker(cam, opt, x, P).healthy());
  P = Mat7::Identity();
  P(3, 3) = -1e-3;
  CHECK_FALSE(BearingOnlyTracker(cam, opt, x, P).healthy());
  Vec7 xn = x;
  xn(4) = INFINITY;
  CHECK_FALSE(BearingOnlyTracker(cam, opt, xn, Mat7::Identity()).healthy());
  // A given P is symmetrised on the way in (so asymmetry can only arise inside the filter).
  P = Mat7::Identity();
  P(0, 1) = 0.1;
  const BearingOnlyTracker t(cam, opt, x, P);
  CHECK(t.P() == t.P().transpose());
  CHECK(t.P()(0, 1) == 0.05);
}

// ---------------------------------------------------------------------------------------------
// Monte Carlo consistency

namespace {

// One run of the known-camera experiment. The camera circles c at radius 3 m and 0.5 rad/s,
// always looking at c (1.5 m/s sideways, 86 degrees of arc in 3 s: strong parallax, and the
// acceleration of a circle, which bearing-only tracking needs), 20 Hz, 60 frames, pixel noise
// 1 px. The truth is drawn from the tracker's own prior: its frame-0 pixel is uv0 (the
// tracker gets uv0 plus noise, and back-projection is linear, so the ray error is exactly
// N(0, P_X')), its inverse depth along the optical axis is N(w0, sigma_w^2), its frame-0
// camera-frame velocity N(0, sigma_v^2 I); it then moves with a piecewise constant
// acceleration N(0, sigma_acc^2 I) per step, which is the tracker's process model.
struct RunResult {
  bool visible = true;  // the target stayed in front and in the image at every frame
  int gated = 0;
  Vec6 error = Vec6::Zero();  // truth - estimate, [p_w ; v_w], at the last frame
  Mat6 P = Mat6::Zero();
  double sd_pos_first = 0.0, sd_pos_last = 0.0;  // sqrt(trace) of the world position covariance
};

struct McSetup {
  Pinhole cam;
  BotOptions opt;
  double dt = 0.05;
  int frames = 60;
  double sigma_px = 1.0;
  double rho = 3.0, omega = 0.5;
  Vec3 centre = Vec3(0.0, 0.0, 1.0);
  Mat6 ego_cov = Mat6::Zero();  // noise of the ego-motion given to the tracker (0: known camera)
  bool tell_ego_cov = true;     // give the tracker that covariance (false: hide it)
  bool score_in_camera = false; // score [p_c ; v_c] of the last frame instead of the world
};

McSetup consistencySetup() {
  McSetup s;
  s.cam.fx = s.cam.fy = 250;  // wide angle (104 x 88 degrees) so the target stays in view
  s.opt.inverse_depth_mean = 1.0 / s.rho;
  s.opt.inverse_depth_sigma = 0.03;
  s.opt.sigma_velocity = 0.1;
  s.opt.sigma_acc = 0.1;
  return s;
}

RunResult runTracker(const McSetup& s, std::uint64_t seed) {
  Rng rng(seed, 0, "bot consistency");
  auto normal3 = [&rng]() { return Vec3(rng.normal(), rng.normal(), rng.normal()); };
  auto normal2 = [&rng]() { return Vec2(rng.normal(), rng.normal()); };
  auto poseAt = [&s](int k) { return circlingPose(s.centre, s.rho, -kPi / 2 + s.omega * s.dt * k); };
  RunResult out;

  const Vec2 uv0(s.cam.cx + 20.0, s.cam.cy - 10.0);
  const double w_true = s.opt.inverse_depth_mean + s.opt.inverse_depth_sigma * rng.normal();
  const Vec3 v_c0 = s.opt.sigma_velocity * normal3();
  SE3 T_prev = poseAt(0);
  Vec3 p_w = T_prev.R * (backProject(s.cam, uv0) / w_true) + T_prev.t;
  Vec3 v_w = T_prev.R * v_c0;
  BearingOnlyTracker tracker(s.cam, s.opt, uv0 + s.sigma_px * normal2(), s.sigma_px);
  Mat6 L_ego = Mat6::Zero();  // Cholesky factor of the ego-motion noise, for sampling tau
  if (!s.ego_cov.isZero(0.0)) {
    const Eigen::LLT<Mat6> llt(s.ego_cov);
    REQUIRE(llt.info() == Eigen::Success);
    L_ego = llt.matrixL();
  }

  auto positionSd = [](const BearingOnlyTracker& t, const SE3& T) {
    Vec6 y;
    Eigen::Matrix<double, 6, 7> J;
    if (!botToWorld(t.x(), T, &y, &J)) return std::numeric_limits<double>::infinity();
    return std::sqrt((J * t.P() * J.transpose()).topLeftCorner<3, 3>().trace());
  };
  out.sd_pos_first = positionSd(tracker, T_prev);

  for (int k = 1; k <= s.frames; ++k) {
    const Vec3 a_w = s.opt.sigma_acc * normal3();
    p_w += v_w * s.dt + a_w * (0.5 * s.dt * s.dt);
    v_w += a_w * s.dt;
    const SE3 T_k = poseAt(k);
    EgoMotion m = egoMotionBetween(T_prev, T_k, s.dt);
    if (!s.ego_cov.isZero(0.0)) {
      // The tracker gets an estimate whose perturbation to the truth is tau ~ N(0, cov):
      // true = (R_est Exp(dtheta), T_est + dT), so R_est = R Exp(-dtheta), T_est = T - dT.
      Vec6 n;
      n << normal3(), normal3();
      const Vec6 tau = L_ego * n;
      m.R = m.R * so3Exp(-tau.tail<3>());
      m.T = m.T - tau.head<3>();
      if (s.tell_ego_cov) m.cov = s.ego_cov;
    }
    tracker.predict(m);
    T_prev = T_k;
    const Vec3 p_c = T_k.R.transpose() * (p_w - T_k.t);
    const Vec2 uv = project(s.cam, p_c);
    if (p_c.z() <= 0.0 || !inImage(s.cam, uv)) {
      out.visible = false;
      return out;
    }
    const BearingOnlyTracker::UpdateResult r = tracker.update(uv + s.sigma_px * normal2(), s.sigma_px);
    if (!r.accepted) ++out.gated;
  }

  const SE3 T_score = s.score_in_camera ? SE3::Identity() : T_prev;
  Vec6 truth;
  if (s.score_in_camera) {
    truth << T_prev.R.transpose() * (p_w - T_prev.t), T_prev.R.transpose() * v_w;
  } else {
    truth << p_w, v_w;
  }
  Vec6 y;
  Eigen::Matrix<double, 6, 7> J;
  REQUIRE(botToWorld(tracker.x(), T_score, &y, &J));
  out.error = truth - y;
  out.P = J * tracker.P() * J.transpose();
  out.P = 0.5 * (out.P + out.P.transpose()).eval();
  out.sd_pos_last = positionSd(tracker, T_score);
  return out;
}

// Mean NEES over the runs of the errors against P scaled by `scale`.
double meanNees(const std::vector<RunResult>& runs, double scale) {
  double sum = 0.0;
  for (const RunResult& r : runs) sum += neesOf(r.error, scale * r.P);
  return sum / static_cast<double>(runs.size());
}

std::vector<RunResult> runAll(const McSetup& s, int runs) {
  std::vector<RunResult> out;
  for (int i = 0; i < runs; ++i) {
    out.push_back(runTracker(s, 1000 + static_cast<std::uint64_t>(i)));
    REQUIRE(out.back().visible);  // the design keeps every run's target in view
  }
  return out;
}

}  // namespace

TEST_CASE("tracker world estimate is consistent with a known circling camera", "[bot][statistical]") {
  // Test size: N = 200 runs (seeds 1000..1199), 6-dof world error [p_w ; v_w] at the last frame
  // (3 s, 60 updates). Under consistency N * mean NEES ~ chi2(6 N); the two-sided 99.9 %
  // interval of the mean is [5.21, 6.87], so a correct filter fails with probability 0.1 %
  // (and, the seeds being fixed, either always or never). The prior is narrower than the
  // defaults (inverse depth 9 % relative, velocity 0.1 m/s): with wider priors the EKF is
  // measurably inconsistent (docs/bot.md, section 12), which this test is not about.
  constexpr int kRuns = 200;
  const McSetup s = consistencySetup();
  const std::vector<RunResult> runs = runAll(s, kRuns);
  const MeanBand band = chiSquareMeanBand(6, kRuns, 0.999);
  const double nees = meanNees(runs, 1.0);
  INFO("mean NEES " << nees << ", band [" << band.lower << ", " << band.upper << "]");
  CHECK(nees >= band.lower);
  CHECK(nees <= band.upper);
  // The criterion can fail: a covariance too small or too large by a factor 2 is rejected.
  CHECK(meanNees(runs, 0.5) > band.upper);
  CHECK(meanNees(runs, 2.0) < band.lower);
  // And the estimates converged: the world position sd at least halved from frame 0 (it is
  // then limited by the velocity the process noise keeps uncertain).
  double first = 0.0, last = 0.0;
  for (const RunResult& r : runs) {
    first += r.sd_pos_first / kRuns;
    last += r.sd_pos_last / kRuns;
  }
  INFO("mean position sd: first frame " << first << " m, last frame " << last << " m");
  CHECK(last < first / 2.0);
}

TEST_CASE("tracker stays consistent through a noisy ego-motion only when told its covariance",
          "[bot][statistical]") {
  // Test size: N = 200 runs, 6-dof error in the last camera frame [p_c ; v_c] (botToWorld with
  // the identity pose), two-sided 99.9 % interval of the mean NEES. Each step's ego-motion is
  // perturbed by tau ~ N(0, C), dT 3 mm and dtheta 3 mrad per step (0.75 px of rotation per
  // frame, more than the pixel noise). With C given to predict the NEES must lie in the
  // interval; with C hidden the same runs must exceed it, so the ego-motion Jacobian J_m is
  // what makes the difference. (At 1 cm per step the tracker is overconfident even when told,
  // mean NEES about 9: docs/bot.md, section 12.)
  constexpr int kRuns = 200;
  McSetup s = consistencySetup();
  s.score_in_camera = true;
  s.ego_cov.diagonal() << 9e-6, 9e-6, 9e-6, 9e-6, 9e-6, 9e-6;
  const MeanBand band = chiSquareMeanBand(6, kRuns, 0.999);
  const double told = meanNees(runAll(s, kRuns), 1.0);
  s.tell_ego_cov = false;
  const double hidden = meanNees(runAll(s, kRuns), 1.0);
  INFO("mean NEES with the ego-motion covariance " << told << ", without " << hidden << ", band [" << band.lower
                                                  << ", " << band.upper << "]");
  CHECK(told >= band.lower);
  CHECK(told <= band.upper);
  CHECK(hidden > band.upper);
}

// ---------------------------------------------------------------------------------------------
// Tracker bank

namespace {

Frame frameOf(int index, const std::vector<std::pair<int, Vec2>>& features, double sigma = 1.0) {
  Frame f;
  f.index = index;
  f.t = 0.05 * index;
  for (const auto& [id, uv] : features) f.features.push_back(FeatureMeasurement{id, uv, sigma});
  return f;
}

EgoMotion still() { return ego(Vec3::Zero(), Vec3::Zero(), 0.05); }

}  // namespace

TEST_CASE("tracker bank creates, updates and deletes trackers and never re-creates a deleted id",
          "[bot][unit]") {
  const Pinhole cam;
  TrackerBankOptions opt;
  opt.delete_after_misses = 3;
  TrackerBank bank(cam, opt);
  const Vec2 a(300, 200), b(100, 400), c(500, 100);

  bank.update(frameOf(0, {{1, a}, {2, b}}));
  CHECK(bank.report().created == 2);
  CHECK(bank.report().trackers == 2);
  CHECK(bank.size() == 2);
  REQUIRE(bank.tracker(1) != nullptr);
  CHECK(bank.tracker(3) == nullptr);

  bank.predict(still());
  bank.update(frameOf(1, {{1, a}, {2, b}, {3, c}}));
  CHECK(bank.report().updated == 2);
  CHECK(bank.report().created == 1);
  CHECK(bank.report().trackers == 3);
  // Fused, not re-created: the same as a lone tracker created, predicted and updated.
  BearingOnlyTracker lone(cam, opt.bot, a, 1.0);
  lone.predict(still());
  REQUIRE(lone.update(a, 1.0).accepted);
  CHECK_MATRIX_NEAR(bank.tracker(1)->x(), lone.x(), 0.0);
  CHECK_MATRIX_NEAR(bank.tracker(1)->P(), lone.P(), 0.0);

  // Id 2 disappears: deleted at its third consecutive miss, not before.
  for (int k = 2; k <= 4; ++k) {
    bank.predict(still());
    bank.update(frameOf(k, {{1, a}, {3, c}}));
    INFO("frame " << k);
    CHECK(bank.report().updated == 2);
    CHECK(bank.report().deleted == (k == 4 ? 1 : 0));
    CHECK((bank.tracker(2) != nullptr) == (k < 4));
  }
  // It comes back: retired, so no new tracker.
  bank.predict(still());
  bank.update(frameOf(5, {{1, a}, {2, b}, {3, c}}));
  CHECK(bank.report().created == 0);
  CHECK(bank.tracker(2) == nullptr);
  CHECK(bank.size() == 2);

  // An accepted measurement resets the miss count: id 3 misses twice, is seen, misses twice.
  for (int k = 6; k <= 10; ++k) {
    bank.predict(still());
    bank.update(frameOf(k, k == 8 ? std::vector<std::pair<int, Vec2>>{{1, a}, {3, c}}
                                  : std::vector<std::pair<int, Vec2>>{{1, a}}));
  }
  CHECK(bank.tracker(3) != nullptr);

  const std::vector<TrackerEstimate> est = bank.estimates(SE3::Identity());
  REQUIRE(est.size() == 2);
  CHECK(est[0].id == 1);
  CHECK(est[0].first_frame == 0);
  CHECK(est[0].age == 10);
  CHECK(est[1].id == 3);
  CHECK(est[1].first_frame == 1);
  CHECK(est[1].age == 9);
}

TEST_CASE("tracker bank respects max_trackers and takes a skipped feature once there is room", "[bot][unit]") {
  const Pinhole cam;
  TrackerBankOptions opt;
  opt.max_trackers = 2;
  opt.delete_after_misses = 1;
  TrackerBank bank(cam, opt);
  bank.update(frameOf(0, {{4, Vec2(10, 10)}, {7, Vec2(20, 20)}, {9, Vec2(30, 30)}}));
  CHECK(bank.report().created == 2);
  CHECK(bank.size() == 2);
  CHECK(bank.tracker(4) != nullptr);
  CHECK(bank.tracker(7) != nullptr);
  CHECK(bank.tracker(9) == nullptr);
  bank.predict(still());
  bank.update(frameOf(1, {{4, Vec2(10, 10)}, {9, Vec2(30, 30)}}));  // 7 missed once: deleted, room for 9
  CHECK(bank.report().deleted == 1);
  CHECK(bank.report().created == 1);
  CHECK(bank.tracker(9) != nullptr);
  CHECK(bank.size() == 2);
}

TEST_CASE("tracker bank gates an outlier and reports predictions behind the camera", "[bot][unit]") {
  const Pinhole cam;
  TrackerBankOptions opt;
  TrackerBank bank(cam, opt);
  bank.update(frameOf(0, {{1, Vec2(300, 200)}, {2, Vec2(350, 250)}}));
  bank.predict(still());
  bank.update(frameOf(1, {{1, Vec2(300, 260)}, {2, Vec2(350.5, 250)}}));  // 60 px off for id 1
  CHECK(bank.report().gated == 1);
  CHECK(bank.report().updated == 1);
  CHECK(bank.size() == 2);

  bank.predict(ego(kPi * Vec3::UnitY(), Vec3::Zero(), 0.05));  // the camera turns around
  bank.update(frameOf(2, {{1, Vec2(300, 200)}, {2, Vec2(350, 250)}}));
  CHECK(bank.report().behind == 2);
  CHECK(bank.report().updated == 0);
  CHECK(bank.report().gated == 0);
}

TEST_CASE("tracker bank estimates map the covariance to the world and add the pose covariance", "[bot][unit]") {
  const Pinhole cam;
  TrackerBankOptions opt;
  opt.bot.inverse_depth_mean = 0.0;  // id 5 starts at infinity: no world estimate
  TrackerBank bank_inf(cam, opt);
  bank_inf.update(frameOf(0, {{5, Vec2(300, 200)}}));
  const std::vector<TrackerEstimate> inf = bank_inf.estimates(SE3::Identity());
  REQUIRE(inf.size() == 1);
  CHECK_FALSE(inf[0].finite);

  TrackerBank bank(cam, TrackerBankOptions{});
  bank.update(frameOf(0, {{5, Vec2(300, 200)}, {6, Vec2(10, 470)}}));
  const SE3 T_wc = pose(Vec3(0.4, -1.0, 0.2), Vec3(1.0, 2.0, 1.5));
  Mat6 P_pose = Mat6::Zero();
  P_pose.diagonal() << 0.01, 0.02, 0.03, 1e-3, 2e-3, 3e-3;
  P_pose(0, 5) = P_pose(5, 0) = 1e-3;
  const std::vector<TrackerEstimate> without = bank.estimates(T_wc);
  const std::vector<TrackerEstimate> with = bank.estimates(T_wc, &P_pose);
  REQUIRE(without.size() == 2);
  REQUIRE(with.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    const BearingOnlyTracker* t = bank.tracker(without[i].id);
    REQUIRE(t != nullptr);
    Vec6 y;
    Eigen::Matrix<double, 6, 7> J_y_x;
    Mat6 J_y_pose;
    REQUIRE(botToWorld(t->x(), T_wc, &y, &J_y_x, &J_y_pose));
    CHECK(without[i].finite);
    CHECK_MATRIX_NEAR(without[i].y, y, 0.0);
    CHECK_MATRIX_NEAR(without[i].x, t->x(), 0.0);
    CHECK_MATRIX_NEAR(without[i].P, J_y_x * t->P() * J_y_x.transpose(), 1e-14);
    CHECK_MATRIX_NEAR(with[i].P, J_y_x * t->P() * J_y_x.transpose() + J_y_pose * P_pose * J_y_pose.transpose(), 1e-14);
    CHECK(with[i].P == with[i].P.transpose());
  }
}

// ---------------------------------------------------------------------------------------------
// Process noise with a vertical part, and the IMM of motion modes

TEST_CASE("process noise with a vertical part: none along world up when its sd is 0, isotropic when equal",
          "[bot][unit]") {
  const Vec7 x0 = testStates()[0].x;
  Mat7 P0 = Mat7::Identity() * 0.01;
  P0(3, 3) = 0.02;
  const SE3 a = pose(Vec3(0.3, -1.1, 0.4), Vec3(1.2, -0.7, 1.5));
  const SE3 b = pose(Vec3(0.35, -1.0, 0.45), Vec3(1.25, -0.68, 1.52));
  const EgoMotion m = egoMotionBetween(a, b, 0.05);
  CHECK_MATRIX_NEAR(m.up, b.R.transpose() * Vec3::UnitZ(), 1e-15);
  Vec7 xn = x0, xi = x0, xv = x0, x_nothing = x0;
  Mat7 Pn = P0, Pi = P0, Pv = P0, P_nothing = P0;
  botPredictMoments(&xi, &Pi, m, 0.7, -1.0);       // isotropic (the first version)
  botPredictMoments(&xn, &Pn, m, 0.7, 0.7);        // equal parts
  botPredictMoments(&xv, &Pv, m, 0.7, 0.0);        // horizontal only
  botPredictMoments(&x_nothing, &P_nothing, m, 0.0, 0.0);
  CHECK_MATRIX_NEAR(Pn, Pi, 1e-15);
  CHECK(xv == xi);
  // The added noise, in C_{k+1}: position block Q_X = E[w^2] (dt^2/2)^2 (sh^2 (I - up up^T) + sv^2 up up^T).
  const Mat7 Q = Pv - P_nothing;
  const double w2 = x0(3) * x0(3) + P0(3, 3);
  const double dt = 0.05;
  const Mat3 H = Mat3::Identity() - m.up * m.up.transpose();
  const Mat3 QX = Q.block<3, 3>(0, 0), QXu = Q.block<3, 3>(0, 4), Qu = Q.block<3, 3>(4, 4);
  const Mat3 H2 = 0.49 * w2 * H;
  CHECK_MATRIX_NEAR(QX, (std::pow(dt * dt / 2, 2) * H2).eval(), 1e-15);
  CHECK_MATRIX_NEAR(Qu, (dt * dt * H2).eval(), 1e-15);
  CHECK_MATRIX_NEAR(QXu, (dt * dt * dt / 2 * H2).eval(), 1e-15);
  CHECK(std::abs(m.up.dot(Qu * m.up)) < 1e-18);
}

TEST_CASE("an IMM of identical modes is the single model, and transitions follow the sojourn times", "[bot][unit]") {
  const Pinhole cam;
  BotOptions single;
  single.sigma_acc = 0.4;
  single.sigma_acc_vertical = 0.05;
  BotOptions imm = single;
  imm.modes = {{0.4, 0.05, 2.0}, {0.4, 0.05, 0.5}, {0.4, 0.05, 1.0}};
  BearingOnlyTracker ts(cam, single, Vec2(300.0, 200.0), 1.0);
  BearingOnlyTracker ti(cam, imm, Vec2(300.0, 200.0), 1.0);
  REQUIRE(ti.modeProbabilities().size() == 3);
  CHECK(ti.modeProbabilities()[0] == Approx(2.0 / 3.5));
  const Vec3 c(0.0, 0.0, 1.0);
  Vec3 p_w(0.5, 4.0, 1.2);
  const Vec3 v_w(0.3, -0.2, 0.0);
  SE3 prev = circlingPose(c, 3.0, 0.0);
  for (int k = 1; k <= 30; ++k) {
    const SE3 now = circlingPose(c, 3.0, 0.02 * k);
    const EgoMotion m = egoMotionBetween(prev, now, 0.05);
    ts.predict(m);
    ti.predict(m);
    p_w += 0.05 * v_w;
    Vec2 uv;
    REQUIRE(botMeasure(cam, botState(now.R.transpose() * (p_w - now.t), 1.0, Vec3::Zero()), &uv));
    uv += Vec2(0.3 * std::sin(k), -0.2 * std::cos(k));
    const auto rs = ts.update(uv, 1.0);
    const auto ri = ti.update(uv, 1.0);
    CHECK(rs.accepted == ri.accepted);
    CHECK(rs.chi2 == Approx(ri.chi2).epsilon(1e-9));
    prev = now;
  }
  CHECK_MATRIX_NEAR(ti.x(), ts.x(), 1e-9 * ts.x().norm());
  CHECK_MATRIX_NEAR(ti.P(), ts.P(), 1e-9 * ts.P().norm());
  // Identical likelihoods leave the mode probabilities to the chain: mu_30 = mu_0 T^30.
  Eigen::RowVectorXd mu(3);
  mu << 2.0 / 3.5, 0.5 / 3.5, 1.0 / 3.5;
  for (int k = 0; k < 30; ++k) mu = mu * botModeTransitions(imm.modes, 0.05);
  for (int j = 0; j < 3; ++j) CHECK(ti.modeProbabilities()[static_cast<std::size_t>(j)] == Approx(mu(j)).epsilon(1e-9));
  const Eigen::MatrixXd T = botModeTransitions(imm.modes, 0.1);
  CHECK(T(0, 0) == Approx(std::exp(-0.05)));
  CHECK(T(1, 1) == Approx(std::exp(-0.2)));
  CHECK(T(1, 0) == Approx((1.0 - std::exp(-0.2)) / 2));
  for (int i = 0; i < 3; ++i) CHECK(T.row(i).sum() == Approx(1.0));
}
