// Uses slambot::sim: loads a scenario file, runs its estimator and prints the mean pose NEES.
#include <cmath>
#include <cstdio>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: run_scenario SCENARIO.yaml\n");
    return 2;
  }
  const sim::LoadResult r = sim::loadScenarioFile(argv[1], {"duration=1"});
  for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", sim::formatDiagnostic(e).c_str());
  if (!r.scenario) return 2;
  const sim::RunResult run = sim::runEstimator(*r.scenario, {});
  double sum = 0;
  int n = 0;
  for (const sim::FrameMetrics& m : run.frames)
    if (std::isfinite(m.nees_pose)) {
      sum += m.nees_pose;
      ++n;
    }
  std::printf("%s: %zu frames, %d scored, mean pose NEES %.3f\n", r.scenario->name.c_str(), run.frames.size(), n,
              n ? sum / n : NAN);
  return n > 0 ? 0 : 1;
}
