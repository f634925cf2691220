// Tests of Davison's delayed particle initialisation (slam/landmarks/particle_depth,
// slam/monoslam/particle_candidates): the Jacobians of the ray, of a depth hypothesis' pixel
// and of the conversion to XYZ against central differences at ordinary and hard points; the
// particle set's reweighting and pruning; and, through MonoSlam, the depth distribution of a
// feature of known depth collapsing onto it within the frames its parallax allows.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/landmarks/particle_depth.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "tests/slam/camera_pose_vector.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;
using Vec7 = Eigen::Matrix<double, 7, 1>;

namespace {

Vec4 lookingAlongX(const Vec3& theta) {
  Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitZ();
  R.col(2) = Vec3::UnitX();
  return rotationToQuat(R * so3Exp(theta));
}

using slam_test::camPose;
using slam_test::camVector;

std::vector<CameraPoseQ> testPoses() {
  return {CameraPoseQ{},
          CameraPoseQ{Vec3(1.2, -0.7, 1.5), lookingAlongX(Vec3(0.3, -0.5, 1.1))},
          CameraPoseQ{Vec3(2000.0, -1500.0, 300.0), lookingAlongX(Vec3(-0.2, 0.4, 0.1))},
          CameraPoseQ{Vec3(0.4, 2.0, -0.3), 1.01 * lookingAlongX(Vec3(0.7, 0.2, -0.4))},
          CameraPoseQ{Vec3(0.1, 0.2, 0.3), lookingAlongX(Vec3(0.0, 0.0, std::acos(-1.0)))}};  // turned by pi
}

std::vector<Vec2> testPixels(const Pinhole& cam) {
  return {Vec2(cam.cx, cam.cy), Vec2(100.3, 400.7), Vec2(-0.5, -0.5), Vec2(cam.width - 0.5, cam.height - 0.5)};
}

// Tolerance of a central difference with step h: 1e-7 of the Jacobian's size plus rounding.
double tolFor(const Eigen::MatrixXd& J, double y_scale, double h) {
  return 1e-7 * std::max(1.0, J.cwiseAbs().maxCoeff()) + 1e-14 * std::max(1.0, y_scale) / h;
}

}  // namespace

TEST_CASE("viewingRay: J_ray_cam and J_ray_uv against central differences", "[particle][jacobian]") {
  const Pinhole cam;
  for (const CameraPoseQ& T : testPoses()) {
    for (const Vec2& uv : testPixels(cam)) {
      Eigen::Matrix<double, 6, 7> J_cam;
      Eigen::Matrix<double, 6, 2> J_uv;
      const Ray6 ray = viewingRay(cam, T, uv, &J_cam, &J_uv);
      CHECK(ray.tail<3>().norm() == Approx(1.0).epsilon(1e-14));
      CHECK(ray.head<3>() == T.r_wc);
      const double h = 1e-6 * std::max(1.0, T.r_wc.cwiseAbs().maxCoeff());
      const Eigen::MatrixXd Nc = numericJacobian(
          [&](const Vec7& c) { return Eigen::VectorXd(viewingRay(cam, camPose(c), uv)); }, camVector(T), 1e-6);
      // Position columns: the step is relative to the position's size (the 2.5 km pose).
      Eigen::MatrixXd Nr = numericJacobian(
          [&](const Vec3& r) {
            CameraPoseQ Tp = T;
            Tp.r_wc = r;
            return Eigen::VectorXd(viewingRay(cam, Tp, uv));
          },
          T.r_wc, h);
      INFO("pose r = " << T.r_wc.transpose() << ", uv = " << uv.transpose());
      CHECK_MATRIX_NEAR(J_cam.leftCols<3>(), Nr, tolFor(Nr, ray.cwiseAbs().maxCoeff(), h));
      CHECK_MATRIX_NEAR(J_cam.rightCols<4>(), Nc.rightCols<4>(), tolFor(Nc, 1.0, 1e-6));
      // The radial direction of q is no rotation: J_h_q q = 0.
      CHECK((J_cam.block<3, 4>(3, 3) * T.q_wc).norm() < 1e-12);
      const Eigen::MatrixXd Nu =
          numericJacobian([&](const Vec2& p) { return Eigen::VectorXd(viewingRay(cam, T, p)); }, uv, 1e-3);
      CHECK_MATRIX_NEAR(J_uv, Nu, 1e-9);
    }
  }
}

TEST_CASE("predictRayHypothesis: pixel, J_uv_cam and J_uv_ray against central differences", "[particle][jacobian]") {
  const Pinhole cam;
  const CameraPoseQ T0{Vec3(0.3, -0.2, 1.4), lookingAlongX(Vec3(0.05, -0.1, 0.2))};
  for (const Vec2& uv : testPixels(cam)) {
    const Ray6 ray = viewingRay(cam, T0, uv);
    // Seen again from a camera moved sideways and turned a little, and from the creating
    // camera itself (zero baseline: every hypothesis on the same pixel).
    for (const CameraPoseQ& T : {CameraPoseQ{Vec3(0.35, -0.1, 1.45), lookingAlongX(Vec3(0.06, -0.12, 0.21))}, T0,
                                 CameraPoseQ{Vec3(0.3, -0.2, 1.4), 1.01 * lookingAlongX(Vec3(0.05, -0.1, 0.2))}}) {
      for (double lambda : {0.5, 2.7, 5.0, 300.0}) {
        LandmarkPrediction pr;
        if (!predictRayHypothesis(cam, T, ray, lambda, &pr)) continue;
        if (&T == &T0 || (T.r_wc - T0.r_wc).norm() == 0.0) CHECK((pr.uv - uv).norm() < 1e-9 * (1.0 + lambda));
        auto pix = [&](const CameraPoseQ& Tc, const Ray6& y) {
          LandmarkPrediction p;
          predictRayHypothesis(cam, Tc, y, lambda, &p);
          return Eigen::VectorXd(p.uv);
        };
        const Eigen::MatrixXd Nc = numericJacobian([&](const Vec7& c) { return pix(camPose(c), ray); }, camVector(T), 1e-6);
        const Eigen::MatrixXd Nx = numericJacobian([&](const Ray6& y) { return pix(T, y); }, ray, 1e-7);
        INFO("uv " << uv.transpose() << ", lambda " << lambda);
        CHECK_MATRIX_NEAR(pr.J_uv_cam, Nc, tolFor(Nc, 700.0, 1e-6));
        CHECK_MATRIX_NEAR(pr.J_uv_x, Nx, tolFor(Nx, 700.0, 1e-7) + 1e-6 * Nx.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST_CASE("rayToXyz: J_p_ray and the depth term against central differences", "[particle][jacobian]") {
  const Pinhole cam;
  for (const CameraPoseQ& T : testPoses()) {
    for (const Vec2& uv : testPixels(cam)) {
      const Ray6 ray = viewingRay(cam, T, uv);
      for (double mean : {0.5, 3.2, 1e4}) {
        const double var = 0.04 * mean * mean;
        Eigen::Matrix<double, 3, 6> J;
        Eigen::Matrix3d Q;
        const Eigen::Vector3d p = rayToXyz(ray, mean, var, &J, &Q);
        CHECK((p - (ray.head<3>() + mean * ray.tail<3>())).norm() < 1e-9 * (1.0 + p.norm()));
        const double h = 1e-6 * std::max(1.0, ray.cwiseAbs().maxCoeff());
        const Eigen::MatrixXd N = numericJacobian(
            [&](const Ray6& y) { return Eigen::VectorXd(rayToXyz(y, mean, var, nullptr, nullptr)); }, ray, h);
        CHECK_MATRIX_NEAR(J, N, tolFor(N, p.cwiseAbs().maxCoeff(), h));
        // Q = var J_p_lambda J_p_lambda^T with J_p_lambda by central differences in the mean.
        const double hl = 1e-6 * mean;
        const Eigen::Vector3d Jl = (rayToXyz(ray, mean + hl, var, nullptr, nullptr) -
                                    rayToXyz(ray, mean - hl, var, nullptr, nullptr)) / (2.0 * hl);
        CHECK_MATRIX_NEAR(Q, var * Jl * Jl.transpose(), 1e-6 * var + 1e-14 * std::max(1.0, p.norm()) / hl * var);
      }
    }
  }
}

TEST_CASE("DepthParticles: uniform start, reweighting in logs, pruning below p / N, statistics", "[particle][unit]") {
  ParticleDepthOptions o;  // 100 over 0.5-5 m, prune 0.05
  DepthParticles d(o);
  REQUIRE(d.size() == 100);
  CHECK(d.spacing() == Approx(0.045));
  CHECK(d.depths().front() == Approx(0.5225));
  CHECK(d.depths().back() == Approx(4.9775));
  CHECK(d.mean() == Approx(2.75));
  // A uniform distribution over [0.5, 5] has variance 4.5^2 / 12; the cells reproduce it exactly.
  CHECK(d.variance() == Approx(4.5 * 4.5 / 12.0).epsilon(1e-12));

  // Every hypothesis ruled out: nothing changes.
  CHECK_FALSE(d.reweight(std::vector<double>(100, -INFINITY)));
  CHECK(d.size() == 100);

  // A Gaussian likelihood around 2 m with sd 0.2 m, with an offset of -1e4 that a product of
  // raw likelihoods would underflow on.
  std::vector<double> l;
  for (double x : d.depths()) l.push_back(-1e4 - 0.5 * (x - 2.0) * (x - 2.0) / 0.04);
  REQUIRE(d.reweight(l));
  double sum = 0.0;
  for (double p : d.probabilities()) sum += p;
  CHECK(sum == Approx(1.0).epsilon(1e-12));
  // Survivors: the hypotheses whose normalised Gaussian weight over the grid is at least
  // 0.05 / 100, counted here independently of the class.
  const DepthParticles fresh(o);
  double z = 0.0;
  for (double x : fresh.depths()) z += std::exp(-0.5 * (x - 2.0) * (x - 2.0) / 0.04);
  int expected = 0;
  for (double x : fresh.depths())
    if (std::exp(-0.5 * (x - 2.0) * (x - 2.0) / 0.04) / z >= 0.05 / 100.0) ++expected;
  CHECK(d.size() == expected);
  CHECK(d.size() < 100);
  CHECK(d.mean() == Approx(2.0).margin(0.01));
  // Truncated at about 2.8 sigma: the variance a little below 0.04 plus the cell term.
  CHECK(d.variance() > 0.9 * 0.04);
  CHECK(d.variance() < 0.04 + d.spacing() * d.spacing() / 12.0 + 1e-9);
  // A second, sharper likelihood: pruning is relative to the hypotheses left.
  const int before = d.size();
  l.clear();
  for (double x : d.depths()) l.push_back(-0.5 * (x - 2.1) * (x - 2.1) / 0.0025);
  REQUIRE(d.reweight(l));
  CHECK(d.size() < before);
  for (double p : d.probabilities()) CHECK(p >= 0.05 / before * 0.999);
}

namespace {

// The collapse scene: a camera looking along world +y, translating along x at v with no
// rotation, sees a feature straight ahead at depth d (on the optical axis at frame 0) and
// six known points near the image corners that pin the camera. Measurements are exact.
struct CollapseScene {
  Pinhole cam;
  double v = 0.02, d = 1.5;
  SE3 pose(double t) const {
    SE3 T;
    T.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    T.t = Eigen::Vector3d(v * t, 0.0, 1.5);
    return T;
  }
  std::vector<Eigen::Vector3d> known() const {
    return {{-3.0, 5.0, 3.5}, {3.0, 5.0, 3.5}, {-3.0, 5.0, -0.5}, {3.0, 5.0, -0.5}, {-1.5, 5.0, 3.5}, {1.5, 5.0, -0.5}};
  }
  Eigen::Vector3d feature() const { return {0.0, d, 1.5}; }
  Frame measure(int k, double t) const {
    Frame f;
    f.index = k;
    f.t = t;
    const auto K = known();
    for (std::size_t i = 0; i < K.size(); ++i) f.features.push_back({100 + static_cast<int>(i), projectWorld(cam, pose(t), K[i]), 1.0});
    f.features.push_back({7, projectWorld(cam, pose(t), feature()), 1.0});
    return f;
  }
};

// The filter of the collapse scene: XYZ features started by particles (conversion at
// convert_ratio), trying to initialise every frame so that the one unmapped feature becomes
// the candidate, a near-exact camera prior and the scene's known points.
MonoSlam collapseFilter(const CollapseScene& s, double convert_ratio) {
  MonoSlamOptions o;
  o.landmark = LandmarkKind::Xyz;
  o.particle_depth_init = true;
  o.particle.convert_ratio = convert_ratio;
  o.min_matched = 1000;
  o.max_new_per_frame = 1;
  o.process.sigma_linear_acc = 0.01;
  o.process.sigma_angular_acc = 0.01;
  MonoSlam::InitialCamera ic;
  ic.T_wc = s.pose(0.0);
  ic.v_w = Eigen::Vector3d(s.v, 0, 0);
  ic.sigma_position = 1e-4;
  ic.sigma_orientation = 1e-4;
  ic.sigma_velocity = 1e-3;
  ic.sigma_angular_velocity = 1e-3;
  MonoSlam f(s.cam, o, ic);
  const auto K = s.known();
  for (std::size_t i = 0; i < K.size(); ++i) f.addKnownLandmark(100 + static_cast<int>(i), K[i], 1e-8 * Eigen::Matrix3d::Identity());
  return f;
}

}  // namespace

TEST_CASE("particle depth collapses onto the true depth within the frames the parallax allows", "[particle][monoslam][unit]") {
  // Frame bound, from the geometry. The candidate's ray comes from frame 0; at frame j the
  // baseline is b_j = v j dt, perpendicular to the ray, so hypothesis lambda is seen
  // f b_j (1/lambda - 1/d) px from the truth. Each frame's innovation covariance is about
  // 2 sigma^2 I: the pixel's sigma^2, plus sigma^2 from the ray's own direction uncertainty,
  // which projects to the same sigma at every depth (the camera's is negligible here). The
  // weights after k frames are then a Gaussian in inverse depth rho,
  //   N(rho; 1/d, s_k^2),   s_k = sqrt(2) sigma / (f v dt sqrt(sum_{j<=k} j^2)),
  // times the uniform prior in depth over [0.5, 5] m (density 1/rho^2 in rho, on
  // [0.2, 2] 1/m). The bound is the first k at which that continuous density, mapped to depth,
  // has sd / mean < 0.3, computed here by quadrature; the filter's 100 cells, pruning and
  // camera noise may move the conversion by one frame. (To first order, sd/d = s_k d, the bound
  // would be 11 frames; the skew of 1/rho and the far prior make it later.)
  const CollapseScene s;
  const double dt = 1.0 / 30.0, sigma = 1.0, ratio = 0.3;
  int kbound = 0;
  double sum_j2 = 0.0;
  for (int k = 1; k <= 60 && kbound == 0; ++k) {
    sum_j2 += static_cast<double>(k) * k;
    const double sk = std::sqrt(2.0) * sigma / (s.cam.fx * s.v * dt * std::sqrt(sum_j2));
    double w = 0.0, m1 = 0.0, m2 = 0.0;
    for (int i = 0; i <= 40000; ++i) {
      const double rho = 0.2 + 1.8 * i / 40000.0, lambda = 1.0 / rho;
      const double p = std::exp(-0.5 * std::pow((rho - 1.0 / s.d) / sk, 2)) / (rho * rho);
      w += p, m1 += p * lambda, m2 += p * lambda * lambda;
    }
    const double mean = m1 / w, sd = std::sqrt(std::max(m2 / w - mean * mean, 0.0));
    if (sd / mean < ratio) kbound = k;
  }
  REQUIRE(kbound == 14);

  MonoSlam f = collapseFilter(s, ratio);

  f.update(s.measure(0, 0.0));
  REQUIRE(f.candidates().has(7));
  REQUIRE_FALSE(f.hasFeature(7));
  int converted_at = -1;
  for (int k = 1; k <= 30 && converted_at < 0; ++k) {
    const double t = k * dt;
    f.predict(t);
    f.update(s.measure(k, t));
    REQUIRE_FALSE(f.diverged());
    if (f.hasFeature(7)) {
      converted_at = k;
      break;
    }
    const ParticleCandidates::Candidate* c = f.candidates().find(7);
    REQUIRE(c != nullptr);
    // The truth is never pruned: it lies within the surviving hypotheses' span (half a cell).
    INFO("frame " << k << ": " << c->particles.size() << " hypotheses, mean " << c->particles.mean());
    CHECK(c->particles.depths().front() - 0.5 * c->particles.spacing() <= s.d);
    CHECK(c->particles.depths().back() + 0.5 * c->particles.spacing() >= s.d);
  }
  INFO("converted at frame " << converted_at << ", bound " << kbound);
  CHECK(converted_at >= kbound - 1);
  CHECK(converted_at <= kbound + 1);
  // The XYZ point: on the true depth within its own uncertainty, with sd/depth just below 0.3.
  LandmarkEstimate e;
  for (const LandmarkEstimate& l : f.landmarks())
    if (l.id == 7) e = l;
  REQUIRE(e.id == 7);
  const Eigen::Vector3d err = e.p_w - s.feature();
  const double nees = err.dot(e.P_p.ldlt().solve(err));
  CHECK(nees < 11.34);  // chi-square(3) at 0.99
  const double sd_y = std::sqrt(e.P_p(1, 1));  // the depth direction is world y
  // p_w.y() is the converted mean depth (the ray runs along world y from y = 0); the ray's
  // own uncertainty adds a little to the depth term.
  CHECK(sd_y < 1.01 * ratio * e.p_w.y());
  CHECK(sd_y > 0.5 * ratio * e.p_w.y());
  // From then on an XYZ feature: 60 more frames of exact measurements shrink its depth
  // uncertainty and it stays consistent with the truth.
  for (int k = converted_at + 1; k <= converted_at + 60; ++k) {
    f.predict(k * dt);
    f.update(s.measure(k, k * dt));
    REQUIRE_FALSE(f.diverged());
  }
  for (const LandmarkEstimate& l : f.landmarks())
    if (l.id == 7) e = l;
  const Eigen::Vector3d err2 = e.p_w - s.feature();
  CHECK(err2.dot(e.P_p.ldlt().solve(err2)) < 11.34);
  CHECK(std::sqrt(e.P_p(1, 1)) < 0.5 * sd_y);
  CHECK(f.report().init.started == 1);
  CHECK(f.report().init.converted == 1);
  CHECK(f.report().init.given_up == 0);
}

TEST_CASE("a candidate that is not matched is given up after max_failed_matches failures", "[particle][monoslam][unit]") {
  const CollapseScene s;
  MonoSlamOptions o;
  o.landmark = LandmarkKind::Xyz;
  o.particle_depth_init = true;
  o.min_matched = 1000;
  o.max_new_per_frame = 1;
  MonoSlam::InitialCamera ic;
  ic.T_wc = s.pose(0.0);
  ic.v_w = Eigen::Vector3d(s.v, 0, 0);
  MonoSlam f(s.cam, o, ic);
  const auto K = s.known();
  for (std::size_t i = 0; i < K.size(); ++i) f.addKnownLandmark(100 + static_cast<int>(i), K[i], 1e-8 * Eigen::Matrix3d::Identity());
  f.update(s.measure(0, 0.0));
  REQUIRE(f.candidates().has(7));
  for (int k = 1; k <= 9; ++k) {
    f.predict(k / 30.0);
    Frame fr = s.measure(k, k / 30.0);
    fr.features.pop_back();  // feature 7 not found
    f.update(fr);
    REQUIRE(f.candidates().has(7));
    CHECK(f.candidates().find(7)->failed == k);
  }
  f.predict(10 / 30.0);
  Frame fr = s.measure(10, 10 / 30.0);
  fr.features.back().uv += Eigen::Vector2d(80.0, 0.0);  // far outside every hypothesis' gate: a failed match too
  f.update(fr);
  CHECK_FALSE(f.candidates().has(7));
  CHECK_FALSE(f.hasFeature(7));
  CHECK(f.retired(7));
  CHECK(f.report().init.given_up == 1);
  CHECK(f.report().init.lost_in_init == 1);
}

TEST_CASE("ParticleCandidates: the ray block's covariance at creation and the XYZ block's at conversion", "[particle][unit]") {
  // A 13-state camera block with a full covariance; the candidate's block must be
  // P_yy = J_cam P_cc J_cam^T + sigma^2 J_uv J_uv^T, P_yc = J_cam P_c(r,q); after conversion
  // P_pp = J_p_y P_yy J_p_y^T + var h h^T and P_pc = J_p_y P_yc, with J_p_y = [I, mean I].
  const Pinhole cam;
  EkfState state(64);
  Eigen::Matrix<double, 13, 1> x = Eigen::Matrix<double, 13, 1>::Zero();
  x.segment<3>(0) = Vec3(0.2, -0.1, 1.5);
  x.segment<4>(3) = lookingAlongX(Vec3(0.02, -0.03, 0.05));
  Eigen::Matrix<double, 13, 13> A;
  for (int i = 0; i < 13; ++i)
    for (int j = 0; j < 13; ++j) A(i, j) = 1e-3 * std::sin(1.0 + i * 13 + j * 7);
  const Eigen::MatrixXd Pc = A * A.transpose() + 1e-6 * Eigen::MatrixXd::Identity(13, 13);
  const BlockId camera = state.addBlock(-1, x, Pc);
  CameraPoseQ T;
  T.r_wc = x.segment<3>(0);
  T.q_wc = x.segment<4>(3);
  ParticleDepthOptions o;
  o.convert_ratio = 10.0;  // convert at the first matched frame
  ParticleCandidates c(o);
  const Vec2 uv(250.0, 300.0);
  const double sigma = 1.5;
  c.add(state, camera, cam, T, 7, uv, sigma, 0);
  REQUIRE(c.has(7));
  const BlockId ray_block = c.find(7)->block;
  Eigen::Matrix<double, 6, 7> J_cam;
  Eigen::Matrix<double, 6, 2> J_uv;
  const Ray6 ray = viewingRay(cam, T, uv, &J_cam, &J_uv);
  const int co = state.block(camera).offset, ro = state.block(ray_block).offset;
  const Eigen::MatrixXd Pyy = state.P().block(ro, ro, 6, 6), Pyc = state.P().block(ro, co, 6, 13);
  CHECK_MATRIX_NEAR(Pyy, J_cam * Pc.topLeftCorner(7, 7) * J_cam.transpose() + sigma * sigma * J_uv * J_uv.transpose(), 1e-15);
  CHECK_MATRIX_NEAR(Pyc, J_cam * Pc.topRows(7), 1e-15);

  // A second camera 10 cm to the side sees the point at 2 m along the ray.
  CameraPoseQ T2 = T;
  T2.r_wc += 0.1 * quatToRotation(T.q_wc).col(0);
  FeatureMeasurement m{7, Vec2::Zero(), sigma};
  LandmarkPrediction pr;
  REQUIRE(predictRayHypothesis(cam, T2, ray, 2.0, &pr));
  m.uv = pr.uv;
  const std::map<int, const FeatureMeasurement*> by_id{{7, &m}};
  // The reweighting the candidate will do, computed here to know the converted mean and variance.
  DepthParticles expected(o);
  std::vector<double> l;
  for (double lambda : expected.depths()) {
    LandmarkPrediction p;
    predictRayHypothesis(cam, T2, ray, lambda, &p);
    const Eigen::Matrix2d S = blockInnovationCovariance(state, camera, ray_block, p, sigma);
    const Eigen::Vector2d nu = m.uv - p.uv;
    l.push_back(-0.5 * nu.dot(S.ldlt().solve(nu)) - 0.5 * std::log(S.determinant()));
  }
  REQUIRE(expected.reweight(l));
  const ParticleCandidates::Outcome out = c.update(state, camera, cam, T2, by_id, 13.8, 5.0, 2);
  REQUIRE(out.converted.size() == 1);
  CHECK_FALSE(c.has(7));
  const BlockId pb = out.converted[0].block;
  REQUIRE(state.block(pb).size == 3);
  const double mean = expected.mean(), var = expected.variance();
  Eigen::Matrix<double, 3, 6> J;
  Eigen::Matrix3d Q;
  const Eigen::Vector3d p = rayToXyz(ray, mean, var, &J, &Q);
  const int po = state.block(pb).offset, co2 = state.block(camera).offset;
  CHECK_MATRIX_NEAR(Eigen::VectorXd(state.segment(pb)), p, 1e-12);
  CHECK_MATRIX_NEAR(state.P().block(po, po, 3, 3), J * Pyy * J.transpose() + Q, 1e-12);
  CHECK_MATRIX_NEAR(state.P().block(po, co2, 3, 13), J * Pyc, 1e-14);
  // The camera block is untouched: a candidate's measurement never updates the EKF.
  CHECK_MATRIX_NEAR(state.P().block(co2, co2, 13, 13), Pc, 0.0);
}

TEST_CASE("a point beyond max_depth is converted below max_depth and far from the truth", "[particle][monoslam][unit]") {
  // The range is wrong by construction (docs/landmarks.md 7.4): a point at 10 m, hypotheses
  // over 0.5-5 m. The near hypotheses are ruled out first and the rest (about 2-5 m) is
  // already narrower than 0.3 of its mean, so the candidate converts within a few frames
  // (3 by the model of the collapse test at 0.1 m/s) at a depth below 5 m, its sd well under
  // the distance to the truth.
  CollapseScene s;
  s.d = 10.0;
  s.v = 0.1;
  MonoSlam f = collapseFilter(s, ParticleDepthOptions{}.convert_ratio);
  f.update(s.measure(0, 0.0));
  int converted_at = -1;
  for (int k = 1; k <= 10 && converted_at < 0; ++k) {
    f.predict(k / 30.0);
    f.update(s.measure(k, k / 30.0));
    if (f.hasFeature(7)) converted_at = k;
  }
  INFO("converted at frame " << converted_at);
  REQUIRE(converted_at > 0);
  CHECK(converted_at <= 4);
  LandmarkEstimate e;
  for (const LandmarkEstimate& l : f.landmarks())
    if (l.id == 7) e = l;
  REQUIRE(e.id == 7);
  const double depth = e.p_w.y(), sd = std::sqrt(e.P_p(1, 1));
  INFO("converted depth " << depth << " m, sd " << sd << " m");
  CHECK(depth < f.options().particle.max_depth);
  CHECK((s.d - depth) / sd > 5.0);
}
