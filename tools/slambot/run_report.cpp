// What `slambot run` and `slambot replay` print of a run.
#include "run_report.hpp"

#include <cmath>
#include <cstdio>

#include "cli_common.hpp"

namespace cli {

namespace {

std::string num(const nlohmann::json& v, const char* fmt = "%.3f") {
  if (v.is_null()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v.get<double>());
  return b;
}

std::string count(const nlohmann::json& v) { return v.is_null() ? "n/a" : std::to_string(v.get<long long>()); }

}  // namespace

void printClassification(const nlohmann::json& cls, int runs) {
  const std::string method = cls.contains("method") ? cls["method"].get<std::string>() + ", " : std::string();
  const std::string pooled = runs > 0 ? ", pooled over " + std::to_string(runs) + " runs" : std::string();
  std::printf("classifier    %salpha %s%s; precision and recall of 'moving' over decided records\n", method.c_str(),
              num(cls["alpha"], "%g").c_str(), pooled.c_str());
  for (const char* view : {"first", "final"}) {
    const auto& v = cls[view];
    const auto& fa = v["false_alarm"];
    std::printf("  %-11s precision %s, recall %s, false alarms %s (%s of %s static decided; 95%% CI [%s, %s], alpha "
                "%s), undecided %s of %s records\n",
                view, num(v["precision"]).c_str(), num(v["recall"]).c_str(), num(fa["rate"], "%.4f").c_str(),
                count(fa["alarms"]).c_str(), count(fa["static_decided"]).c_str(), num(fa["ci95"][0], "%.4f").c_str(),
                num(fa["ci95"][1], "%.4f").c_str(), fa["alpha_inside"].get<bool>() ? "inside" : "outside",
                num(v["undecided_share"]).c_str(), count(v["records"]).c_str());
  }
}

void printRunReport(const sim::Scenario& s, const sim::RunResult& r, const nlohmann::json& j) {
  const long long run = static_cast<long long>(r.run);
  std::printf("scenario      %s (hash %s, seed %llu, run %lld), %s\n", s.name.c_str(),
              j["scenario_hash"].get<std::string>().c_str(), static_cast<unsigned long long>(s.seed), run,
              r.planar ? "planar robot, point landmarks"
                       : (j["landmark"].get<std::string>() + " features").c_str());
  std::printf("frames        %zu estimated of %zu%s\n", r.estimate.size(), r.frames.size(),
              r.diverged ? (" (diverged: " + r.divergence + ")").c_str() : "");
  // The estimator's own verdict, without the truth (docs/consistency.md sec. 5).
  const auto& h = j["health"];
  if (h["outcome"] == "inconsistent")
    std::printf("health        inconsistent from frame %d (the run goes on): %s\n", h["frame"].get<int>(),
                h["reason"].get<std::string>().c_str());
  else
    std::printf("health        %s%s\n", h["outcome"].get<std::string>().c_str(),
                h["innovation_test"].is_null() ? " (no innovation test for this estimator)" : "");
  std::printf("gauge         %s\n", j["gauge"].get<std::string>().c_str());
  // A sensor the estimator does not take is said, so nobody reads it into the figures.
  for (const sim::SensorUse& u : r.sensors)
    if (u.used < u.events)
      std::printf("sensor        %s %d: %ld of %ld events not used by %s\n", slam::sensorKindName(u.kind), u.id, u.events - u.used,
                  u.events, r.estimator.c_str());
  const auto& n = j["mean_nees"];
  const auto& dof = j["nees_dof"];
  std::printf("mean NEES     pose %s (%d dof), position %s (%d), orientation %s (%d), landmarks %s (%d, %lld values)\n",
              num(n["pose"]).c_str(), dof["pose"].get<int>(), num(n["position"]).c_str(), dof["position"].get<int>(),
              num(n["orientation"]).c_str(), dof["orientation"].get<int>(), num(n["landmark"]).c_str(),
              dof["landmark"].get<int>(), n["landmark_values"].get<long long>());
  std::printf("NIS per dof   %s\n", num(j["nis"]["per_dof"]).c_str());
  const auto& e = j["error"];
  if (!e["position_m"].is_null())
    std::printf("error         position RMSE %s m (max %s), orientation RMSE %s deg\n",
                num(e["position_m"]["rmse"], "%.4f").c_str(), num(e["position_m"]["max"], "%.4f").c_str(),
                num(nlohmann::json(e["orientation_rad"]["rmse"].get<double>() * 180 / M_PI)).c_str());
  if (j.contains("sim3_aligned") && j["sim3_aligned"].contains("unavailable"))
    std::printf("Sim(3) ATE    n/a: %s\n", j["sim3_aligned"]["unavailable"].get<std::string>().c_str());
  else if (j.contains("sim3_aligned"))
    std::printf("Sim(3) ATE    %s m RMSE (scale %s)\n", num(j["sim3_aligned"]["position_m"]["rmse"], "%.4f").c_str(),
                num(j["sim3_aligned"]["scale"], "%.4f").c_str());
  // Trackers: the mean NEES over every scored tracker-frame of the run (its ANEES), and RMSE.
  if (j.contains("trackers")) {
    const long long tn = n["tracker_values"].get<long long>();
    if (tn > 0)
      std::printf("tracker ANEES %s (6 dof, over %lld tracker-frames), RMSE position %s m, velocity %s m/s\n",
                  num(n["tracker"]).c_str(), tn, num(j["tracker_rmse"]["position_m"], "%.4f").c_str(),
                  num(j["tracker_rmse"]["velocity_mps"], "%.4f").c_str());
    else
      std::printf("tracker ANEES n/a (no tracker was scored)\n");
  }
  if (j.contains("classification")) printClassification(j["classification"]);
  std::printf("final map     %d features, %d converged, %d on moving objects\n",
              j["final_map"]["landmarks"].get<int>(), j["final_map"]["converged"].get<int>(),
              j["final_map"]["on_moving_objects"].get<int>());
  if (j.contains("image")) {
    const auto& im = j["image"];
    std::printf("front end     %lld tracks (median %s frames), tracked error median %s px / p95 %s px, "
                "mismatches %s (rate)\n",
                im["tracks"]["count"].get<long long>(),
                im["tracks"]["length_frames"].is_null() ? "-" : num(im["tracks"]["length_frames"]["median"], "%.0f").c_str(),
                im["error_px"]["matched"].is_null() ? "-" : num(im["error_px"]["matched"]["median"], "%.3f").c_str(),
                im["error_px"]["matched"].is_null() ? "-" : num(im["error_px"]["matched"]["p95"], "%.3f").c_str(),
                num(im["mismatch"]["rate"], "%.4f").c_str());
  }
  const double ms = r.estimate.empty() ? 0.0 : 1e3 * r.seconds / r.estimate.size();
  std::printf("filter time   %.3f ms per frame\n", ms);
  if (r.image && !r.frames.empty())
    std::printf("image time    render %.2f ms, front end %.2f ms per frame\n", 1e3 * r.render_seconds / r.frames.size(),
                1e3 * r.frontend_seconds / r.frames.size());
}

int runExitCode(const sim::RunResult& r, bool fail_on_diverged, bool fail_on_inconsistent, const char* verb) {
  if ((fail_on_diverged || fail_on_inconsistent) && r.diverged) {
    std::fprintf(stderr, "slambot %s: the run diverged at frame %d (%s; %s): exit %d\n", verb, r.diverged_frame,
                 r.divergence.c_str(), fail_on_diverged ? "--fail-on-diverged" : "--fail-on-inconsistent", kExitNoResult);
    return kExitNoResult;
  }
  if (fail_on_inconsistent && r.innovation_health.inconsistent()) {
    std::fprintf(stderr, "slambot %s: the run is inconsistent from frame %d (%s; --fail-on-inconsistent): exit %d\n",
                 verb, r.innovation_health.first_failed_frame, r.innovation_health.reason.c_str(), kExitNoResult);
    return kExitNoResult;
  }
  return kExitOk;
}

}  // namespace cli
