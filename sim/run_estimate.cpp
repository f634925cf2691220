#include "sim/run_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sim {

namespace {

// Costs measured on room_walkers and straight (10 s and 200 s runs, 10^6 ground points),
// rounded up.
constexpr double kBaseMemory = 150e6;          // the process with its libraries (OSMesa, OpenCV) [B]
constexpr double kMemoryPerPoint = 250;        // a point of the world (static or on an object) [B]
constexpr double kMemoryPerRunFrame = 600;     // a frame's metrics and trajectories kept by run [B]
constexpr double kMemoryPerPixel = 64;         // image mode: colour, depth, ids, pyramids [B]
constexpr double kMemoryPerMotionFrame = 152;  // camera.jitter type process_model: 19 doubles a frame [B]
constexpr double kCameraBytesPerFrame = 800;   // simulate: truth_cam.tum, rates and state lines [B]
constexpr double kBytesPerMeasurement = 125;   // measurements.csv + measurement_truth.csv lines [B]
constexpr double kBytesPerImuSample = 640;     // imu.csv + imu_truth.csv lines (627 measured, 17 digits) [B]
constexpr double kBytesPerMovingPoint = 90;    // truth_points.csv line of a moving point per frame [B]
constexpr double kBytesPerObjectFrame = 100;   // truth_objects.csv line [B]
constexpr double kBytesPerStaticPoint = 80;    // truth_points.csv line of a static point (once) [B]
constexpr double kRunBytesPerFrame = 1800;     // run: est/truth TUM and ov_eval, est_cam_cov.txt, metrics.csv (1690 measured) [B]

struct Sizes {
  double frames = 0, statics = 0, moving = 0, objects = 0;
};

Sizes sizesOf(const Scenario& s) {
  Sizes z;
  z.frames = s.frameCount();
  z.statics = static_cast<double>(s.world.target.points.size());
  for (const PointSetConfig& p : s.world.points)
    z.statics += p.where == PointSetConfig::Where::Explicit ? static_cast<double>(p.points.size()) : p.count;
  for (const ObjectConfig& o : s.world.objects) z.moving += o.feature_count;
  z.objects = static_cast<double>(s.world.objects.size());
  return z;
}

double worldMemory(const Scenario& s, const Sizes& z) {
  double m = kBaseMemory + (z.statics + z.moving) * kMemoryPerPoint;
  if (s.sensor.type == SensorConfig::Type::Image)
    m += kMemoryPerPixel * s.camera.intrinsics.width * static_cast<double>(s.camera.intrinsics.height);
  // The process-model motion keeps its state at every frame (sim/process_motion.hpp).
  if (s.camera.jitter.type == JitterConfig::Type::ProcessModel) m += kMemoryPerMotionFrame * z.frames;
  return m;
}

// The estimator's state: MonoSLAM's covariance over the camera (13) and up to max_landmarks
// features of at most 6 parameters, dense, with as much again for the update's temporaries.
double estimatorMemory(const Scenario& s) {
  using T = EstimatorConfig::Type;
  const T t = s.estimator.type;
  if (t != T::MonoSlam && t != T::MonoSlamBot && t != T::Oracle) return 0;
  const double n = 13.0 + 6.0 * s.estimator.monoslam.max_landmarks;
  return 2.0 * n * n * 8.0;
}

std::string basisOf(const Sizes& z) {
  char b[160];
  std::snprintf(b, sizeof b, "%.3g frames, %.3g static points, %.3g points on %.3g objects", z.frames, z.statics,
                z.moving, z.objects);
  return b;
}

}  // namespace

ResourceEstimate estimateSimulate(const Scenario& s) {
  const Sizes z = sizesOf(s);
  ResourceEstimate e;
  e.memory_bytes = worldMemory(s, z);
  e.output_bytes = z.statics * kBytesPerStaticPoint +
                   z.frames * (kCameraBytesPerFrame + z.moving * kBytesPerMovingPoint + z.objects * kBytesPerObjectFrame +
                               (z.statics + z.moving) * kBytesPerMeasurement);
  for (const ImuConfig& imu : s.imus) e.output_bytes += (std::floor(s.duration * imu.rate_hz) + 1.0) * kBytesPerImuSample;
  e.basis = basisOf(z);
  if (!s.imus.empty()) e.basis += ", " + std::to_string(s.imus.size()) + " IMU(s)";
  return e;
}

ResourceEstimate estimateRun(const Scenario& s, bool writes_output) {
  const Sizes z = sizesOf(s);
  ResourceEstimate e;
  e.memory_bytes = worldMemory(s, z) + estimatorMemory(s) + z.frames * kMemoryPerRunFrame;
  e.output_bytes = writes_output ? z.frames * kRunBytesPerFrame : 0.0;
  e.basis = basisOf(z);
  return e;
}

ResourceEstimate estimateBatch(const Scenario& s, int runs, int jobs) {
  const ResourceEstimate one = estimateRun(s, true);
  ResourceEstimate e;
  e.memory_bytes = kBaseMemory + std::max(1, std::min(jobs, runs)) * (one.memory_bytes - kBaseMemory);
  e.output_bytes = runs * one.output_bytes;
  e.basis = std::to_string(runs) + " runs of " + one.basis;
  return e;
}

std::string formatBytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, ++u;
  char b[32];
  std::snprintf(b, sizeof b, u == 0 || bytes >= 10 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return b;
}

}  // namespace sim
