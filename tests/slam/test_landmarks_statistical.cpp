// Statistical tests of the landmark initialisations: the linearised initial covariance
// P = J_x_cam P_cam J_x_cam^T + J_x_noise N J_x_noise^T must match the spread of landmarks
// initialised from sampled noise. Fixed seeds (slam::Rng), N = 20000 samples per case: the
// standard error of a covariance entry is then <= sqrt(2 / N) ~ 1 % of the largest variance,
// and the tolerance, 5 %, is five of those; a mean NEES over N samples of a k-vector has
// standard deviation sqrt(2 k / N), and the tolerance is five of those plus the small bias of
// the nonlinearity at these noise levels. Each test also checks that the same criterion
// rejects a covariance 10 % too wide in standard deviation, so it cannot pass vacuously.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <functional>

#include "slam/landmarks/landmark_model.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;
using Vec7 = Eigen::Matrix<double, 7, 1>;

namespace {

constexpr int kSamples = 20000;
const double kPi = std::acos(-1.0);

// An ordinary camera: 1.2 m up, looking roughly along world +x, slightly turned.
CameraPoseQ testPose() {
  Mat3 R;
  R.col(0) = -Vec3::UnitY();
  R.col(1) = -Vec3::UnitZ();
  R.col(2) = Vec3::UnitX();
  return CameraPoseQ{Vec3(0.5, -1.0, 1.2), rotationToQuat(R * so3Exp(Vec3(0.1, -0.3, 0.2)))};
}

// Empirical covariance of samples (columns) about their mean.
Eigen::MatrixXd empiricalCovariance(const Eigen::MatrixXd& samples) {
  const Eigen::VectorXd mean = samples.rowwise().mean();
  const Eigen::MatrixXd centred = samples.colwise() - mean;
  return centred * centred.transpose() / static_cast<double>(samples.cols() - 1);
}

// The matrix criterion: max |C_emp - C_lin| <= 5 % of max |C_lin|.
bool covarianceMatches(const Eigen::MatrixXd& C_emp, const Eigen::MatrixXd& C_lin) {
  return (C_emp - C_lin).cwiseAbs().maxCoeff() <= 0.05 * C_lin.cwiseAbs().maxCoeff();
}

// Mean of e^T P^{-1} e over the sample columns, e about the linearisation point x0.
double meanNees(const Eigen::MatrixXd& samples, const Eigen::VectorXd& x0, const Eigen::MatrixXd& P) {
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < samples.cols(); ++i) {
    const Eigen::VectorXd e = samples.col(i) - x0;
    sum += e.dot(ldlt.solve(e));
  }
  return sum / static_cast<double>(samples.cols());
}

std::string kindName(LandmarkKind k) { return landmarkKindName(k); }

// The "direction" part of the parameters: what pixel noise alone moves.
// Inverse scaling: X' (3, rank 2); inverse depth: (theta, phi); XYZ: the point (3, rank 2).
Eigen::VectorXd directionPart(LandmarkKind k, const Eigen::VectorXd& x) {
  if (k == LandmarkKind::InverseDepth) return x.segment<2>(3);
  return x.head<3>();
}

// The linearised initial covariance P of the landmark initialised from uv at T, and kSamples
// landmarks initialised from a camera, pixel and prior value drawn from their distributions
// (camera components independent with sd sigma_cam, the pixel with sd sigma_px, the prior
// variable with its sd), with the stream `seed`.
struct SampledInit {
  LandmarkInit init;
  Eigen::MatrixXd P;
  Eigen::MatrixXd samples;
};
SampledInit sampleInitialisations(LandmarkKind k, const Pinhole& cam, const CameraPoseQ& T, const Vec2& uv,
                                  double sigma_px, const LandmarkPrior& prior, const Vec7& sigma_cam,
                                  std::uint64_t seed) {
  const LandmarkModel& model = landmarkModel(k);
  SampledInit out;
  out.init = model.initialize(cam, T, uv, sigma_px, prior);
  const Eigen::MatrixXd P_cam = sigma_cam.cwiseAbs2().asDiagonal();
  out.P = out.init.J_x_cam * P_cam * out.init.J_x_cam.transpose() +
          out.init.J_x_noise * out.init.noise_cov * out.init.J_x_noise.transpose();
  const double prior_mean = k == LandmarkKind::Xyz ? prior.depth_mean : prior.inverse_depth_mean;
  const double prior_sigma = k == LandmarkKind::Xyz ? prior.depth_sigma : prior.inverse_depth_sigma;
  Rng rng(seed);
  out.samples.resize(model.size(), kSamples);
  for (int i = 0; i < kSamples; ++i) {
    CameraPoseQ Ti = T;
    for (int j = 0; j < 3; ++j) Ti.r_wc(j) += sigma_cam(j) * rng.normal();
    for (int j = 0; j < 4; ++j) Ti.q_wc(j) += sigma_cam(3 + j) * rng.normal();
    const Vec2 uv_noisy(uv.x() + sigma_px * rng.normal(), uv.y() + sigma_px * rng.normal());
    LandmarkPrior pi = prior;
    const double value = prior_mean + prior_sigma * rng.normal();
    if (k == LandmarkKind::Xyz) {
      pi.depth_mean = value;
    } else {
      pi.inverse_depth_mean = value;
    }
    out.samples.col(i) = model.initialize(cam, Ti, uv_noisy, sigma_px, pi).x;
  }
  return out;
}

}  // namespace

TEST_CASE("pixel part of the initial covariance matches re-initialisation from noisy pixels",
          "[landmarks][statistical]") {
  const Pinhole cam;
  const CameraPoseQ T = testPose();
  const double sigma_px = 1.5;  // not 1, where sigma and sigma^2 would agree
  const LandmarkPrior prior;
  for (LandmarkKind k : {LandmarkKind::InverseScaling, LandmarkKind::InverseDepth, LandmarkKind::Xyz}) {
    unsigned pixel_index = 0;
    for (const Vec2& uv : {Vec2(100.3, 400.7), Vec2(cam.cx, cam.cy), Vec2(-0.5, -0.5)}) {
      ++pixel_index;
      INFO(kindName(k) << ", uv " << uv.transpose());
      const LandmarkModel& model = landmarkModel(k);
      const LandmarkInit init = model.initialize(cam, T, uv, sigma_px, prior);
      const Eigen::MatrixXd J_uv = init.J_x_noise.leftCols<2>();
      const Eigen::MatrixXd P_full = J_uv * init.noise_cov.topLeftCorner<2, 2>() * J_uv.transpose();
      const Eigen::Index n = directionPart(k, init.x).size();
      const Eigen::Index off = k == LandmarkKind::InverseDepth ? 3 : 0;
      const Eigen::MatrixXd C_lin = P_full.block(off, off, n, n);

      Rng rng(0x1A2D0000ull + 16 * static_cast<unsigned>(k) + pixel_index);
      Eigen::MatrixXd samples(n, kSamples);
      for (int i = 0; i < kSamples; ++i) {
        const Vec2 uv_noisy(uv.x() + sigma_px * rng.normal(), uv.y() + sigma_px * rng.normal());
        Eigen::VectorXd d = directionPart(k, model.initialize(cam, T, uv_noisy, sigma_px, prior).x);
        if (k == LandmarkKind::InverseDepth) d(0) = init.x(3) + std::remainder(d(0) - init.x(3), 2 * kPi);
        samples.col(i) = d;
      }
      const Eigen::MatrixXd C_emp = empiricalCovariance(samples);
      CHECK_MATRIX_NEAR(C_emp, C_lin, 0.05 * C_lin.cwiseAbs().maxCoeff());
      CHECK_FALSE(covarianceMatches(C_emp, 1.21 * C_lin));
      // The mean stays on the linearisation point (no first-order bias).
      const Eigen::VectorXd mean = samples.rowwise().mean();
      CHECK_MATRIX_NEAR(mean, directionPart(k, init.x), 5.0 * std::sqrt(C_lin.diagonal().maxCoeff() / kSamples));
      if (k == LandmarkKind::InverseDepth) {
        const double nees = meanNees(samples, init.x.segment<2>(3), C_lin);
        CHECK(nees == Approx(2.0).margin(5.0 * std::sqrt(4.0 / kSamples)));
      }
    }
  }
}

TEST_CASE("full initial covariance (camera, pixel, prior) matches sampled initialisations",
          "[landmarks][statistical]") {
  // Camera uncertainty 2 cm and 0.003 per quaternion component, 0.8 px, and priors narrow
  // enough (w / rho 0.5 +- 0.02 1/m, XYZ depth 2 +- 0.05 m) that the second-order terms stay
  // below the test's resolution. With the default 0.5 +- 0.5 the neglected product
  // dw dr_wc in X' = a + w r_wc is as large as the kept w dr_wc and the mean NEES of the
  // inverse scaling point is ~6.3 instead of 4: a property of linearising, not of the code.
  const Pinhole cam;
  const CameraPoseQ T = testPose();
  const double sigma_px = 0.8;
  LandmarkPrior prior;
  prior.inverse_depth_sigma = 0.02;
  prior.depth_sigma = 0.05;
  Eigen::Matrix<double, 7, 1> sigma_cam;
  sigma_cam << 0.02, 0.02, 0.02, 0.003, 0.003, 0.003, 0.003;
  for (LandmarkKind k : {LandmarkKind::InverseScaling, LandmarkKind::InverseDepth, LandmarkKind::Xyz,
                         LandmarkKind::AnchoredInverseScaling}) {
    INFO(kindName(k));
    const LandmarkModel& model = landmarkModel(k);
    const SampledInit si = sampleInitialisations(k, cam, T, Vec2(100.3, 400.7), sigma_px, prior, sigma_cam,
                                                 0x1A2D0100ull + static_cast<unsigned>(k));
    const LandmarkInit& init = si.init;
    const Eigen::MatrixXd& P = si.P;
    const Eigen::MatrixXd& samples = si.samples;
    const Eigen::MatrixXd C_emp = empiricalCovariance(samples);
    CHECK(covarianceMatches(C_emp, P));
    CHECK_FALSE(covarianceMatches(C_emp, 1.21 * P));
    const double dim = model.size();
    const double nees = meanNees(samples, init.x, P);
    CHECK(nees == Approx(dim).margin(5.0 * std::sqrt(2.0 * dim / kSamples) + 0.02 * dim));
    CHECK_FALSE(meanNees(samples, init.x, 1.21 * P) == Approx(dim).margin(5.0 * std::sqrt(2.0 * dim / kSamples) + 0.02 * dim));
  }
}

TEST_CASE("with a wide prior the anchored initialisation stays exact where the world form does not",
          "[landmarks][statistical]") {
  // The prior of the scenarios, w = 0.5 +- 0.5 1/m, and a camera known to 2 cm. Anchored:
  // r0 = r_wc, X' = R d, w = prior, every component linear in what it comes from (only the
  // rotation is nonlinear, and 0.003 is small), so the sampled landmarks match the
  // linearised covariance and their mean NEES is 7. World form X' = R d + w r_wc: the
  // product dw dr_wc is dropped, the covariance misses sigma_w^2 P_r in the X' block and
  // the mean NEES leaves its interval. (Seeds fixed; N = 20000; tolerances as in the file
  // header.)
  const Pinhole cam;
  const CameraPoseQ T = testPose();
  const double sigma_px = 0.8;
  LandmarkPrior prior;
  prior.inverse_depth_mean = 0.5;
  prior.inverse_depth_sigma = 0.5;
  Eigen::Matrix<double, 7, 1> sigma_cam;
  sigma_cam << 0.02, 0.02, 0.02, 0.003, 0.003, 0.003, 0.003;
  for (LandmarkKind k : {LandmarkKind::AnchoredInverseScaling, LandmarkKind::InverseScaling}) {
    INFO(kindName(k));
    const LandmarkModel& model = landmarkModel(k);
    const SampledInit si = sampleInitialisations(k, cam, T, Vec2(100.3, 400.7), sigma_px, prior, sigma_cam,
                                                 0x1A2D0200ull + static_cast<unsigned>(k));
    const Eigen::MatrixXd& P = si.P;
    const Eigen::MatrixXd& samples = si.samples;
    const LandmarkInit& init = si.init;
    const double dim = model.size();
    const double margin = 5.0 * std::sqrt(2.0 * dim / kSamples) + 0.02 * dim;
    const double nees = meanNees(samples, init.x, P);
    const bool matches = covarianceMatches(empiricalCovariance(samples), P);
    if (k == LandmarkKind::AnchoredInverseScaling) {
      CHECK(matches);
      CHECK(nees == Approx(dim).margin(margin));
    } else {
      // The entries still agree to 5 % of the largest (the sigma_w r_wc direction dominates);
      // the NEES, which weighs every direction, shows the missing term: ~6.4 instead of 4.
      CHECK(nees > dim + margin);
    }
  }
}
