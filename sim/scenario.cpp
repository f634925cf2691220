// Derived quantities of the scenario model.

#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>

namespace sim {

int planarFrameCount(const PlanarConfig& p, double duration, std::uint64_t seed) {
  if (p.course == PlanarConfig::Course::HuangCircle)
    return static_cast<int>(std::floor(duration / p.huang.dt + 1e-9)) + 1;
  // The truth of the loop is the same in every run (no noise enters it).
  const int loop = slam::BaileyLoopRun(p.bailey, seed, 0).steps() / p.bailey.observe_every + 1;
  const int within = static_cast<int>(std::floor(duration / (p.bailey.dt * p.bailey.observe_every) + 1e-9)) + 1;
  return std::min(loop, within);
}

int Scenario::frameCount() const {
  if (planar) return planarFrameCount(*planar, duration, seed);
  // The 1e-9 keeps duration * frame_rate = 300 (say) from flooring to 299 through rounding.
  return static_cast<int>(std::floor(duration * camera.frame_rate + 1e-9)) + 1;
}

bool isPlanarEstimator(EstimatorConfig::Type t) {
  using T = EstimatorConfig::Type;
  return t == T::EkfSlam || t == T::IdealEkf || t == T::FejEkf || t == T::OcEkf || t == T::RobocentricEkf ||
         t == T::FastSlam;
}

const char* estimatorTypeName(EstimatorConfig::Type t) {
  switch (t) {
    case EstimatorConfig::Type::Bot: return "bot";
    case EstimatorConfig::Type::MonoSlamBot: return "monoslambot";
    case EstimatorConfig::Type::Oracle: return "oracle";
    case EstimatorConfig::Type::DeadReckoning: return "dead_reckoning";
    case EstimatorConfig::Type::Vislam: return "vislam";
    case EstimatorConfig::Type::EkfSlam: return "ekf_slam";
    case EstimatorConfig::Type::IdealEkf: return "ideal_ekf";
    case EstimatorConfig::Type::FejEkf: return "fej_ekf";
    case EstimatorConfig::Type::OcEkf: return "oc_ekf";
    case EstimatorConfig::Type::RobocentricEkf: return "robocentric_ekf";
    case EstimatorConfig::Type::FastSlam: return "fastslam";
    case EstimatorConfig::Type::MonoSlam: break;
  }
  return "monoslam";
}

}  // namespace sim
