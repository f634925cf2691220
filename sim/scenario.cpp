// Derived quantities of the scenario model.

#include "sim/scenario.hpp"

#include <cmath>

namespace sim {

int Scenario::frameCount() const {
  // The 1e-9 keeps duration * frame_rate = 300 (say) from flooring to 299 through rounding.
  return static_cast<int>(std::floor(duration * camera.frame_rate + 1e-9)) + 1;
}

const char* estimatorTypeName(EstimatorConfig::Type t) {
  switch (t) {
    case EstimatorConfig::Type::Bot: return "bot";
    case EstimatorConfig::Type::MonoSlamBot: return "monoslambot";
    case EstimatorConfig::Type::Oracle: return "oracle";
    case EstimatorConfig::Type::DeadReckoning: return "dead_reckoning";
    case EstimatorConfig::Type::Vislam: return "vislam";
    case EstimatorConfig::Type::MonoSlam: break;
  }
  return "monoslam";
}

}  // namespace sim
