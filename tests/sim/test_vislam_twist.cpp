// How `slambot vislam` prepares the course data's body twist before the filter sees it
// (sim/vislam/vislam_run.hpp, docs/vislam.md "The axes and gyro bias of 03.npz"): the
// forward-left-up velocities of an imu_T_cam (KITTI-360) file turned into the extrinsic's
// forward-right-down frame, and the "level" gyro bias, the mean roll and pitch rates.
#include <catch2/catch.hpp>
#include <cmath>

#include "sim/vislam/vislam_run.hpp"

namespace {

using Axes = sim::VislamRunOptions::ImuTCamVelocities;

// T samples at 10 Hz: roll and pitch rates are a constant bias plus oscillations of whole
// periods over the span (their tilt returns to where it started), yaw turns steadily.
sim::VislamDataset oscillating(sim::VislamKeys keys, const Eigen::Vector3d& bias, int T = 201) {
  sim::VislamDataset d;
  d.path = "synthetic.npz";
  d.keys = keys;
  const double dt = 0.1, span = dt * (T - 1), two_pi = 2.0 * std::acos(-1.0);
  for (int k = 0; k < T; ++k) {
    const double t = 1000.0 + dt * k;
    d.t.push_back(t);
    const double phase = two_pi * (dt * k) / span;
    d.v_b.emplace_back(10.0 + std::sin(phase), 0.2 * std::cos(phase), -0.1);
    d.w_b.push_back(bias + Eigen::Vector3d(0.05 * std::sin(2.0 * phase), 0.03 * std::sin(3.0 * phase), 0.1));
  }
  return d;
}

}  // namespace

TEST_CASE("vislam twist: an imu_T_cam file's FLU velocities turn into the FRD frame, a cam_T_imu file's stay", "[vislam]") {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  sim::VislamDataset d = oscillating(sim::VislamKeys::ImuTCam, zero);
  d.v_b[3] = Eigen::Vector3d(12.0, 0.5, -0.25);
  d.w_b[3] = Eigen::Vector3d(0.01, -0.02, 0.3);
  // A left turn (w_z > 0 in FLU) is a negative yaw rate about FRD's down axis.
  sim::BodyTwist u = sim::bodyTwistOf(d, 3, Axes::Flu, zero);
  CHECK(u.v_b == Eigen::Vector3d(12.0, -0.5, 0.25));
  CHECK(u.w_b == Eigen::Vector3d(0.01, 0.02, -0.3));
  u = sim::bodyTwistOf(d, 3, Axes::Stored, zero);
  CHECK(u.v_b == d.v_b[3]);
  CHECK(u.w_b == d.w_b[3]);
  // The bias is in the filter's frame, so it is subtracted after the axes.
  u = sim::bodyTwistOf(d, 3, Axes::Flu, Eigen::Vector3d(0.001, 0.002, 0.003));
  CHECK(u.w_b.isApprox(Eigen::Vector3d(0.009, 0.018, -0.303), 1e-15));
  d.keys = sim::VislamKeys::CamTImu;
  u = sim::bodyTwistOf(d, 3, Axes::Flu, zero);
  CHECK(u.v_b == d.v_b[3]);
  CHECK(u.w_b == d.w_b[3]);
}

TEST_CASE("vislam twist: the level gyro bias is the mean roll and pitch rate, in the filter's frame", "[vislam]") {
  const Eigen::Vector3d bias(-0.0099, 0.0113, 0.02);
  // Oscillations of whole periods integrate to zero under the trapezoidal rule on uniform
  // samples (to rounding), so the mean rate is the bias; the yaw bias is not estimated.
  sim::VislamDataset d = oscillating(sim::VislamKeys::CamTImu, bias);
  Eigen::Vector3d b = sim::levelGyroBias(d, Axes::Flu);
  CHECK(b.x() == Approx(bias.x()).margin(1e-15));
  CHECK(b.y() == Approx(bias.y()).margin(1e-15));
  CHECK(b.z() == 0.0);
  // An FLU file: the same bias seen in FRD has its y component negated.
  d.keys = sim::VislamKeys::ImuTCam;
  b = sim::levelGyroBias(d, Axes::Flu);
  CHECK(b.x() == Approx(bias.x()).margin(1e-15));
  CHECK(b.y() == Approx(-bias.y()).margin(1e-15));
  CHECK(b.z() == 0.0);
  // Over the first half the oscillation does not close; its residue over the half span bounds
  // the error, as docs/vislam.md states (change of tilt / duration).
  const int half = 101;
  b = sim::levelGyroBias(d, Axes::Stored, half);
  const double span = d.t[half - 1] - d.t[0];
  double tilt_y = 0.0;  // the integral of the y oscillation (1.5 periods) over the half span
  for (int k = 1; k < half; ++k) tilt_y += 0.5 * (d.t[k] - d.t[k - 1]) * ((d.w_b[k - 1].y() - bias.y()) + (d.w_b[k].y() - bias.y()));
  REQUIRE(std::abs(tilt_y) > 0.05);  // the oscillation leaves a residue here
  CHECK(b.y() == Approx(bias.y() + tilt_y / span).margin(1e-14));
  CHECK(std::abs(b.y() - bias.y()) > 1e-3);
  CHECK_THROWS_WITH(sim::levelGyroBias(d, Axes::Stored, 1), Catch::Contains("at least 2 frames"));
}
