// Time of one planar EKF-SLAM step (propagation + a batch update of 5 range-bearing
// observations) against the number of landmarks in the state, as ratios to 10 landmarks
// measured in the same run: the update's O(n^2 m) and the propagation's O(n) rows. Beside it,
// one FastSLAM 2.0 step (the same motion and observations) against landmarks and particles:
// O(N m) for the proposals and landmark updates, O(N L) for each resampling's map copies.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "ratio_reporter.hpp"
#include "slam/planar/fastslam.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/planar/range_bearing.hpp"

namespace {

void BM_PlanarEkfStep(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0));
  // Landmarks on a ring of radius 3 m about the robot, which stays at the origin (zero
  // increments, noise-free observations), so the filter's cost, not its drift, is measured.
  std::vector<slam::Vec2> landmarks;
  for (int i = 0; i < L; ++i) {
    const double a = 2.0 * M_PI * i / L;
    landmarks.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a));
  }
  const slam::Vec3 x0 = slam::Vec3::Zero();
  slam::PlanarEkfOptions o;
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.05;
  slam::PlanarEkfSlam filter(o);
  std::vector<slam::RangeBearingObservation> all;
  for (int i = 0; i < L; ++i) all.push_back({i, slam::rangeBearing(x0, landmarks[static_cast<std::size_t>(i)])});
  filter.observe(all);
  slam::Mat3 Q = slam::Mat3::Zero();
  Q.diagonal() << 1e-6, 1e-6, 1e-6;
  const int m = 5;
  int next = 0;
  std::vector<slam::RangeBearingObservation> z(m);
  for (auto _ : state) {
    filter.propagate(slam::Vec3::Zero(), Q);
    for (int j = 0; j < m; ++j) {
      z[static_cast<std::size_t>(j)] = all[static_cast<std::size_t>(next)];
      next = (next + 1) % L;
    }
    const slam::UpdateReport rep = filter.observe(z);
    benchmark::DoNotOptimize(rep.nis);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["landmarks"] = L;
}

// args: landmarks L, particles N, resampling threshold in per cent (50: the default, 100:
// resampling at every step, the worst case of the copied maps).
void BM_FastSlamStep(benchmark::State& state) {
  const int L = static_cast<int>(state.range(0));
  std::vector<slam::Vec2> landmarks;
  for (int i = 0; i < L; ++i) {
    const double a = 2.0 * M_PI * i / L;
    landmarks.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a));
  }
  const slam::Vec3 x0 = slam::Vec3::Zero();
  slam::FastSlamOptions o;
  o.particles = static_cast<int>(state.range(1));
  o.resample_threshold = static_cast<double>(state.range(2)) / 100.0;
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.05;
  slam::FastSlam filter(o, slam::Rng(1, 0, "bench/fastslam"));
  std::vector<slam::RangeBearingObservation> all;
  for (int i = 0; i < L; ++i) all.push_back({i, slam::rangeBearing(x0, landmarks[static_cast<std::size_t>(i)])});
  filter.observe(all);
  slam::Mat3 Q = slam::Mat3::Zero();
  Q.diagonal() << 1e-6, 1e-6, 1e-6;
  const int m = 5;
  int next = 0;
  std::vector<slam::RangeBearingObservation> z(m);
  int resampled = 0;
  for (auto _ : state) {
    filter.propagate(slam::Vec3::Zero(), Q);
    for (int j = 0; j < m; ++j) {
      z[static_cast<std::size_t>(j)] = all[static_cast<std::size_t>(next)];
      next = (next + 1) % L;
    }
    const slam::FastSlamUpdateReport rep = filter.observe(z);
    resampled += rep.resampled ? 1 : 0;
    benchmark::DoNotOptimize(rep.effective_sample_size);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["landmarks"] = L;
  state.counters["particles"] = static_cast<double>(o.particles);
  state.counters["resampled"] = static_cast<double>(resampled) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_PlanarEkfStep)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FastSlamStep)
    ->ArgsProduct({{10, 40, 160}, {10, 100, 1000}, {50}})
    ->Args({10, 100, 100})
    ->Args({160, 100, 100})
    ->Args({160, 1000, 100})
    ->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_PlanarEkfStep/10"); }
