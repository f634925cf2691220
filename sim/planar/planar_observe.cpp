#include "sim/planar/planar_observe.hpp"

#include <algorithm>
#include <stdexcept>

#include "sim/estimator_factory.hpp"
#include "sim/output_dir.hpp"
#include "sim/planar/planar_run.hpp"
#include "sim/scenario_loader.hpp"
#include "slam/planar/planar_estimator.hpp"

namespace sim {

PlanarObserveResult observePlanar(const Scenario& scenario, const PlanarObserveOptions& o) {
  if (!scenario.planar) throw std::invalid_argument("observePlanar: not a planar robot scenario (no robot: section)");
  using T = EstimatorConfig::Type;
  const T type = scenario.estimator.type;
  if (type == T::FastSlam)
    throw std::invalid_argument(std::string("estimator type '") + estimatorTypeName(type) +
                                "' linearises no joint system (its poses are samples, each particle's landmarks small "
                                "EKFs conditioned on them; docs/planar-slam.md, section 5): the observability study takes "
                                "ekf_slam, ideal_ekf, fej_ekf, oc_ekf or robocentric_ekf");
  if (o.window < 0) throw std::invalid_argument("observePlanar: window must be >= 0 frames");
  Scenario s = scenario;
  s.estimator.observability_from = std::max(0.0, o.from);
  PlanarRun source(s, o.run);
  const std::vector<slam::SensorEvent>* events = &source.next();
  EstimatorSetup setup = makeEstimator(s, source, o.run);
  auto* est = dynamic_cast<slam::PlanarSlamEstimator*>(setup.estimator.get());
  if (!est) throw std::logic_error("observePlanar: the factory made no planar estimator");
  PlanarObserveResult r;
  r.estimator = est->name();
  r.tolerance = o.tolerance;
  int first = -1;
  double t_first = 0.0;
  int landmarks = 0;
  bool restarting = false;  // a window was closed; the next begins at the next scan
  while (true) {
    const int f = source.frameIndex();
    const slam::PlanarObservabilityWindow* before = est->observability();
    for (const slam::SensorEvent& e : *events) est->process(e);
    if (est->observability() != before) restarting = false;  // a new window began at this scan
    if (est->health().diverged) break;
    if (first < 0 && est->observability() && !restarting) {
      first = f, t_first = source.frameTime();
      landmarks = est->frameReport().landmarks;
    }
    const bool last = source.done();
    // Full windows only (a window cut short by the end of the run is not reported), or one
    // window to the end.
    if (first >= 0 && ((o.window > 0 && f - first + 1 == o.window) || (o.window == 0 && last))) {
      const slam::PlanarObservabilityReport rep = est->observability()->report(o.tolerance);
      PlanarObserveWindow w;
      w.first_frame = first, w.last_frame = f;
      w.t_first = t_first, w.t_last = source.frameTime();
      w.landmarks = landmarks;
      w.rows = rep.rows, w.columns = rep.columns;
      w.unobservable = rep.unobservable_directions;
      const Eigen::VectorXd& sv = rep.singular_values;
      const int n = static_cast<int>(sv.size());
      for (int i = 0; i < 4 && n >= 4; ++i) w.smallest(i) = sv(n - 4 + i) / sv(0);
      r.windows.push_back(w);
      est->restartObservability();
      first = -1;
      restarting = true;
    }
    if (last) break;
    events = &source.next();
  }
  return r;
}

nlohmann::json planarObserveSummary(const Scenario& scenario, const PlanarObserveResult& r) {
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["scenario_hash"] = scenarioHash(scenario);
  j["seed"] = scenario.seed;
  j["estimator"] = r.estimator;
  j["tolerance"] = r.tolerance;
  j["windows"] = r.windows.size();
  int lo = -1, hi = -1;
  for (const PlanarObserveWindow& w : r.windows) {
    lo = lo < 0 ? w.unobservable : std::min(lo, w.unobservable);
    hi = std::max(hi, w.unobservable);
  }
  j["unobservable"] = {{"min", lo < 0 ? nlohmann::json(nullptr) : nlohmann::json(lo)},
                       {"max", hi < 0 ? nlohmann::json(nullptr) : nlohmann::json(hi)},
                       {"true_system", 3}};
  return j;
}

void writePlanarObserveDirectory(const Scenario& scenario, const PlanarObserveResult& r, const std::string& dir,
                                 bool overwrite) {
  StagedDirectory out(dir, overwrite);
  {
    TextFile f(out.file("observe.csv"));
    f.printf("window,first_frame,last_frame,t_first,t_last,landmarks,rows,columns,unobservable,sv4_rel,sv3_rel,sv2_rel,sv1_rel\n");
    for (std::size_t i = 0; i < r.windows.size(); ++i) {
      const PlanarObserveWindow& w = r.windows[i];
      f.printf("%zu,%d,%d,%.9f,%.9f,%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g\n", i, w.first_frame, w.last_frame, w.t_first,
               w.t_last, w.landmarks, w.rows, w.columns, w.unobservable, w.smallest(0), w.smallest(1), w.smallest(2),
               w.smallest(3));
    }
    f.close();
  }
  writeFileAtomic(out.file("observe_summary.json"), planarObserveSummary(scenario, r).dump(2) + "\n");
  out.commit();
}

}  // namespace sim
