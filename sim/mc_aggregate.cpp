// Aggregation of a Monte Carlo batch (sim/mc_aggregate.hpp): per-frame sums over runs taken
// in run order, chi-square bands per frame, and the batch figures of mc_summary.json.

#include "sim/mc_aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sim/file_digest.hpp"
#include "sim/montecarlo.hpp"
#include "sim/output_dir.hpp"
#include "sim/scoring/classification.hpp"
#include "sim/scoring/consistency.hpp"
#include "sim/scoring/frame_metrics.hpp"
#include "sim/scoring/image_tracking.hpp"
#include "sim/simulate_output.hpp"

namespace fs = std::filesystem;

namespace sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kConfidence = 0.95;
// Tracker ANEES is also summarised from this frame on, leaving out the first frames of a
// run, where the trackers have just been started from one pixel and their prior.
constexpr int kTrackerSettleFrames = 10;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw BatchError(p.string() + ": cannot open for reading");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// ---- metrics.csv ---------------------------------------------------------------------

using MetricsRow = FrameMetrics;

std::vector<MetricsRow> readMetrics(const fs::path& path) {
  try {
    return readMetricsFile(path.string());
  } catch (const std::runtime_error& e) {
    throw BatchError(e.what());
  }
}

// ---- aggregation ---------------------------------------------------------------------

// Per-frame sums over runs, taken in run order.
struct FrameSums {
  double t = kNaN;
  double nis_sum = 0.0;
  long long nis_dof = 0;
  double landmark_sum = 0.0;
  long long landmark_values = 0;
  double tracker_sum = 0.0;
  long long tracker_values = 0;
};

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Mean of `sum` over `n` values of `dof` each, with its band; NaN when n == 0.
struct BandedMean {
  double mean = kNaN, lower = kNaN, upper = kNaN;
  bool inside = false;
};

BandedMean bandedMean(double sum, long long n, int dof, std::map<long long, ChiSquareBand>& cache) {
  BandedMean b;
  if (n <= 0) return b;
  b.mean = sum / static_cast<double>(n);
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, aneesBand(dof, static_cast<int>(n), kConfidence)).first;
  b.lower = it->second.lower;
  b.upper = it->second.upper;
  b.inside = it->second.contains(b.mean);
  return b;
}

nlohmann::json statisticJson(const AneesAccumulator& acc) {
  const AneesAccumulator::Summary all = acc.summary();
  const AneesAccumulator::Summary early = acc.summary(0, kEarlyFrames - 1);
  return {{"dof", acc.dof()},
          {"frames_scored", all.frames_scored},
          {"frames_inside", all.frames_inside},
          {"fraction_inside", nanToNull(all.fraction_inside)},
          {"pooled", nanToNull(all.anees)},
          {"values", all.count},
          {"early", {{"first_frame", 0},
                     {"last_frame", kEarlyFrames - 1},
                     {"frames_scored", early.frames_scored},
                     {"frames_inside", early.frames_inside},
                     {"fraction_inside", nanToNull(early.fraction_inside)},
                     {"pooled", nanToNull(early.anees)}}}};
}

}  // namespace

namespace batch_files {

nlohmann::json readJsonFile(const fs::path& p) {
  const std::string text = slurp(p);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw BatchError(p.string() + ": not valid JSON: " + e.what());
  }
}

bool runComplete(const fs::path& run_dir) {
  std::error_code ec;
  return fs::is_regular_file(run_dir / "summary.json", ec);
}

std::string runDamage(const fs::path& run_dir) {
  const fs::path summary_path = run_dir / "summary.json";
  nlohmann::json summary;
  try {
    summary = readJsonFile(summary_path);
  } catch (const BatchError& e) {
    return e.what();
  }
  if (!summary.is_object() || !summary.contains("files") || !summary["files"].is_object() || summary["files"].empty())
    return summary_path.string() + ": lists no files with their digests (written by an older slambot?)";
  for (const auto& [name, rec] : summary["files"].items()) {
    const fs::path p = run_dir / name;
    if (name.empty() || name.find('/') != std::string::npos || name == "summary.json" || !rec.is_object() ||
        !rec.contains("bytes") || !rec["bytes"].is_number_unsigned() || !rec.contains("sha256") ||
        !rec["sha256"].is_string())
      return summary_path.string() + ": malformed entry \"" + name + "\" in \"files\"";
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) return p.string() + ": missing (summary.json lists it)";
    const std::optional<FileDigest> d = digestFile(p);
    if (!d) return p.string() + ": cannot be read";
    const auto bytes = rec["bytes"].get<std::uintmax_t>();
    if (d->bytes != bytes)
      return p.string() + ": " + std::to_string(d->bytes) + " bytes, summary.json records " + std::to_string(bytes) +
             " (cut short or appended to)";
    if (d->sha256 != rec["sha256"].get<std::string>())
      return p.string() + ": SHA-256 " + d->sha256 + " differs from the " + rec["sha256"].get<std::string>() +
             " that summary.json records (the file was altered)";
  }
  return "";
}

}  // namespace batch_files

nlohmann::json aggregateBatch(const std::string& batch_dir, const BatchSpec& spec) {
  using batch_files::readJsonFile;
  using batch_files::runComplete;
  const fs::path runs_dir = fs::path(batch_dir) / "runs";
  // The dimensions of the scored errors, from the first complete run's summary.json (a planar
  // robot: pose 3, position 2, heading 1, landmark 2); without "nees_dof", a camera's.
  int dof_pose = 6, dof_position = 3, dof_orientation = 3, dof_landmark = 3;
  for (const int run : spec.plannedRuns()) {
    const fs::path dir = runs_dir / runFolderName(run);
    if (!runComplete(dir)) continue;
    const nlohmann::json summary = readJsonFile(dir / "summary.json");
    if (summary.contains("nees_dof") && summary["nees_dof"].is_object()) {
      const nlohmann::json& d = summary["nees_dof"];
      dof_pose = d.value("pose", 6), dof_position = d.value("position", 3);
      dof_orientation = d.value("orientation", 3), dof_landmark = d.value("landmark", 3);
    }
    break;
  }
  AneesAccumulator pose(dof_pose, kConfidence), position(dof_position, kConfidence),
      orientation(dof_orientation, kConfidence);
  std::map<int, FrameSums> sums;
  std::vector<int> missing;
  int completed = 0;
  nlohmann::json diverged = nlohmann::json::array(), inconsistent = nlohmann::json::array();
  long long frames_per_run = -1;  // of the completed runs (one scenario: all the same)
  nlohmann::json gauge = nullptr;
  double se_pos = 0.0, se_rot = 0.0;
  long long n_pos = 0, n_rot = 0;
  double nis_sum = 0.0, landmark_sum = 0.0, tracker_sum = 0.0;
  long long nis_dof = 0, nis_frames = 0, landmark_values = 0, tracker_values = 0;
  double tracker_se_pos = 0.0, tracker_se_vel = 0.0;
  double ate_sum = 0.0;
  int ate_runs = 0;
  std::string ate_unavailable;  // a run's reason for having no Sim(3) ATE (the first one met)
  long long worst_run = -1;     // the run of the largest mean pose NEES, and that mean
  double worst_nees = 0.0;
  // Classification (runs with a classification.csv): pooled over runs, in run order.
  ClassificationCounts cls_first, cls_final, cls_all;
  int cls_runs = 0;
  double cls_alpha = kNaN;
  // Image mode (runs with an image_measurements.csv): front-end figures pooled over runs.
  ImageTrackingStats image_stats;
  double claimed_sigma = kNaN;
  nlohmann::json image_frontend = nullptr;

  for (const int run : spec.plannedRuns()) {  // run order: every sum below is in run order
    const fs::path dir = runs_dir / runFolderName(run);
    if (!runComplete(dir)) {
      missing.push_back(run);
      continue;
    }
    // A run's figures count only from the files it wrote (probe 8 of issue 13).
    if (const std::string damage = batch_files::runDamage(dir); !damage.empty())
      throw BatchError("run " + std::to_string(run) + " is damaged: " + damage);
    const nlohmann::json summary = readJsonFile(dir / "summary.json");
    const std::vector<MetricsRow> rows = readMetrics(dir / "metrics.csv");
    ++completed;
    if (fs::is_regular_file(dir / "classification.csv")) {
      std::vector<ClassifiedFeature> recs;
      try {
        recs = readClassificationCsv((dir / "classification.csv").string());
      } catch (const std::runtime_error& e) {
        throw BatchError(e.what());
      }
      cls_first.add(countClassifications(recs, ClassificationView::First));
      cls_final.add(countClassifications(recs, ClassificationView::Final));
      cls_all.add(countClassifications(recs, ClassificationView::All));
      ++cls_runs;
      if (summary.contains("classification")) cls_alpha = summary["classification"].value("alpha", kNaN);
    }
    if (fs::is_regular_file(dir / "image_measurements.csv")) {
      if (!summary.contains("image") || !summary["image"].contains("claimed_sigma_px"))
        throw BatchError((dir / "summary.json").string() + ": image_measurements.csv without an 'image' section");
      claimed_sigma = summary["image"]["claimed_sigma_px"].get<double>();
      image_frontend = summary["image"].value("frontend", nlohmann::json(nullptr));
      try {
        image_stats.add(readImageMeasurementsCsv((dir / "image_measurements.csv").string()),
                        readImageTracksCsv((dir / "image_tracks.csv").string()), claimed_sigma);
      } catch (const std::runtime_error& e) {
        throw BatchError(e.what());
      }
    }
    if (gauge.is_null() && summary.contains("gauge")) gauge = summary["gauge"];
    // The run with the largest mean pose NEES: a pooled figure in its band can hide it.
    if (summary.contains("mean_nees") && summary["mean_nees"].contains("pose") && summary["mean_nees"]["pose"].is_number()) {
      const double v = summary["mean_nees"]["pose"].get<double>();
      if (std::isfinite(v) && (worst_run < 0 || v > worst_nees)) worst_run = run, worst_nees = v;
    }
    if (summary.value("diverged", false)) {
      diverged.push_back({{"run", run},
                          {"frame", summary.value("diverged_frame", -1)},
                          {"reason", summary.value("divergence", std::string())}});
    } else if (summary.contains("health") && summary["health"].value("outcome", std::string()) == "inconsistent") {
      const nlohmann::json& h = summary["health"];
      inconsistent.push_back({{"run", run}, {"frame", h.value("frame", -1)}, {"reason", h.value("reason", std::string())}});
    }
    if (summary.contains("frames") && summary["frames"].is_number_integer())
      frames_per_run = std::max(frames_per_run, summary["frames"].get<long long>());
    if (summary.contains("sim3_aligned") && summary["sim3_aligned"].contains("position_m") &&
        summary["sim3_aligned"]["position_m"].is_object()) {
      const nlohmann::json& v = summary["sim3_aligned"]["position_m"]["rmse"];
      if (v.is_number()) ate_sum += v.get<double>(), ++ate_runs;
    } else if (summary.contains("sim3_aligned") && summary["sim3_aligned"].contains("unavailable") &&
               ate_unavailable.empty()) {
      ate_unavailable = "run " + std::to_string(run) + ": " + summary["sim3_aligned"].value("unavailable", std::string());
    }
    for (const MetricsRow& m : rows) {
      try {
        pose.add(m.frame, run, m.nees_pose);
        position.add(m.frame, run, m.nees_position);
        orientation.add(m.frame, run, m.nees_orientation);
      } catch (const std::invalid_argument&) {
        throw BatchError((dir / "metrics.csv").string() + ": frame " + std::to_string(m.frame) + " appears twice");
      }
      FrameSums& s = sums[m.frame];
      if (std::isnan(s.t)) s.t = m.t;
      if (m.nis_dof > 0 && std::isfinite(m.nis)) {
        s.nis_sum += m.nis;
        s.nis_dof += m.nis_dof;
        nis_sum += m.nis;
        nis_dof += m.nis_dof;
        ++nis_frames;
      }
      if (m.landmarks_scored > 0 && std::isfinite(m.landmark_nees_sum)) {
        s.landmark_sum += m.landmark_nees_sum;
        s.landmark_values += m.landmarks_scored;
        landmark_sum += m.landmark_nees_sum;
        landmark_values += m.landmarks_scored;
      }
      if (m.trackers_scored > 0 && std::isfinite(m.tracker_nees_sum)) {
        s.tracker_sum += m.tracker_nees_sum;
        s.tracker_values += m.trackers_scored;
        tracker_sum += m.tracker_nees_sum;
        tracker_values += m.trackers_scored;
        tracker_se_pos += m.tracker_error_position_rms * m.tracker_error_position_rms * m.trackers_scored;
        tracker_se_vel += m.tracker_error_velocity_rms * m.tracker_error_velocity_rms * m.trackers_scored;
      }
      if (std::isfinite(m.error_position)) se_pos += m.error_position * m.error_position, ++n_pos;
      if (std::isfinite(m.error_orientation)) se_rot += m.error_orientation * m.error_orientation, ++n_rot;
    }
  }

  // anees.csv
  std::string csv =
      "frame,t,runs,anees_pose,pose_lower,pose_upper,pose_inside,"
      "position_runs,anees_position,position_lower,position_upper,position_inside,"
      "orientation_runs,anees_orientation,orientation_lower,orientation_upper,orientation_inside,"
      "nis_dof,nis_per_dof,nis_lower,nis_upper,nis_inside,"
      "landmark_values,anees_landmark,landmark_lower,landmark_upper,landmark_inside,"
      "tracker_values,anees_tracker,tracker_lower,tracker_upper,tracker_inside\n";
  const auto fp = pose.frames(), fq = position.frames(), fr = orientation.frames();
  std::map<long long, ChiSquareBand> nis_cache, lm_cache, tr_cache;
  int tracker_frames = 0, tracker_frames_inside = 0, tracker_frames_late = 0, tracker_inside_late = 0;
  auto stat = [](const AneesAccumulator::FrameResult& r, bool with_count) {
    std::string s;
    if (with_count) s += std::to_string(r.count) + ",";
    s += fmt(r.anees) + "," + fmt(r.band.lower) + "," + fmt(r.band.upper) + "," + (r.inside ? "1" : "0");
    return s;
  };
  for (std::size_t i = 0; i < fp.size(); ++i) {
    const FrameSums& s = sums.at(fp[i].frame);
    char t[40];
    std::snprintf(t, sizeof t, "%.9f", s.t);
    const BandedMean nis = bandedMean(s.nis_sum, s.nis_dof, 1, nis_cache);
    const BandedMean lm = bandedMean(s.landmark_sum, s.landmark_values, dof_landmark, lm_cache);
    const BandedMean tr = bandedMean(s.tracker_sum, s.tracker_values, 6, tr_cache);
    if (s.tracker_values > 0) {
      ++tracker_frames;
      tracker_frames_inside += tr.inside ? 1 : 0;
      if (fp[i].frame >= kTrackerSettleFrames) ++tracker_frames_late, tracker_inside_late += tr.inside ? 1 : 0;
    }
    csv += std::to_string(fp[i].frame) + "," + t + "," + stat(fp[i], true) + "," + stat(fq[i], true) + "," +
           stat(fr[i], true) + "," + std::to_string(s.nis_dof) + "," + fmt(nis.mean) + "," + fmt(nis.lower) + "," +
           fmt(nis.upper) + "," + (nis.inside ? "1" : "0") + "," + std::to_string(s.landmark_values) + "," +
           fmt(lm.mean) + "," + fmt(lm.lower) + "," + fmt(lm.upper) + "," + (lm.inside ? "1" : "0") + "," +
           std::to_string(s.tracker_values) + "," + fmt(tr.mean) + "," + fmt(tr.lower) + "," + fmt(tr.upper) + "," +
           (tr.inside ? "1" : "0") + "\n";
  }

  // mc_summary.json
  const std::vector<int> planned = spec.plannedRuns();
  nlohmann::json j;
  j["scenario"] = spec.scenario;
  j["scenario_hash"] = spec.scenario_hash;
  j["seed"] = spec.seed;
  j["version"] = spec.version;
  j["runs"] = spec.runs;
  j["shard"] = spec.shard.whole() ? nlohmann::json(nullptr)
                                  : nlohmann::json({{"index", spec.shard.index}, {"count", spec.shard.count}});
  j["runs_planned"] = planned.size();
  j["completed"] = completed;
  j["missing"] = missing;
  j["partial"] = !spec.shard.whole() || !missing.empty();
  j["diverged"] = {{"count", diverged.size()}, {"runs", diverged}};
  // Runs whose estimator's own health check (no truth: its windowed innovation tests, docs/consistency.md
  // sec. 5) failed without a numerical breakdown; they are scored like the others.
  j["inconsistent"] = {{"count", inconsistent.size()}, {"runs", inconsistent}};
  j["worst_run"] = worst_run < 0 ? nlohmann::json(nullptr)
                                 : nlohmann::json({{"run", worst_run}, {"mean_nees_pose", worst_nees}});
  // What the figures below stand on (issue 13, probe 6): a batch whose every run diverged at
  // frame 1 scores one frame per run, and its ANEES must not read as a result.
  const long long run_frames_planned = frames_per_run < 0 ? -1 : frames_per_run * static_cast<long long>(planned.size());
  const long long healthy = completed - static_cast<long long>(diverged.size() + inconsistent.size());
  j["coverage"] = {
      {"runs_planned", planned.size()},
      {"runs_completed", completed},
      {"runs_diverged", diverged.size()},
      {"runs_inconsistent", inconsistent.size()},
      {"runs_healthy", healthy},
      {"frames_per_run", frames_per_run < 0 ? nlohmann::json(nullptr) : nlohmann::json(frames_per_run)},
      {"run_frames_planned", run_frames_planned < 0 ? nlohmann::json(nullptr) : nlohmann::json(run_frames_planned)},
      {"run_frames_scored", pose.summary().count},
      {"fraction_scored", run_frames_planned > 0
                              ? nlohmann::json(static_cast<double>(pose.summary().count) / static_cast<double>(run_frames_planned))
                              : nlohmann::json(nullptr)}};
  // "no_usable_runs": nothing completed, or every completed run diverged. The CLI exits 3.
  j["result"] = completed > static_cast<int>(diverged.size()) ? "ok" : "no_usable_runs";
  j["confidence"] = kConfidence;
  j["anees"] = {{"pose", statisticJson(pose)},
                {"position", statisticJson(position)},
                {"orientation", statisticJson(orientation)},
                {"landmark", {{"dof", dof_landmark},
                              {"pooled", landmark_values ? nanToNull(landmark_sum / landmark_values) : nullptr},
                              {"values", landmark_values}}},
                {"tracker", {{"dof", 6},
                             {"pooled", tracker_values ? nanToNull(tracker_sum / tracker_values) : nullptr},
                             {"values", tracker_values},
                             {"frames_scored", tracker_frames},
                             {"fraction_inside", tracker_frames ? nanToNull(double(tracker_frames_inside) / tracker_frames) : nullptr},
                             {"settled", {{"first_frame", kTrackerSettleFrames},
                                          {"frames_scored", tracker_frames_late},
                                          {"fraction_inside", tracker_frames_late ? nanToNull(double(tracker_inside_late) / tracker_frames_late) : nullptr}}}}}};
  j["tracker_rmse"] = {{"position_m", tracker_values ? nanToNull(std::sqrt(tracker_se_pos / tracker_values)) : nullptr},
                       {"velocity_mps", tracker_values ? nanToNull(std::sqrt(tracker_se_vel / tracker_values)) : nullptr},
                       {"values", tracker_values}};
  j["nis"] = {{"per_dof", nis_dof ? nanToNull(nis_sum / nis_dof) : nullptr}, {"dof", nis_dof}, {"run_frames", nis_frames}};
  j["rmse"] = {{"position_m", n_pos ? nanToNull(std::sqrt(se_pos / n_pos)) : nullptr},
               {"orientation_rad", n_rot ? nanToNull(std::sqrt(se_rot / n_rot)) : nullptr},
               {"values", n_pos}};
  j["sim3_ate_rmse_m"] = {{"mean", ate_runs ? nanToNull(ate_sum / ate_runs) : nullptr}, {"runs", ate_runs}};
  if (!ate_unavailable.empty()) j["sim3_ate_rmse_m"]["unavailable"] = ate_unavailable;
  j["gauge"] = gauge;
  if (cls_runs > 0)
    j["classification"] = {{"runs", cls_runs},
                           {"alpha", nanToNull(cls_alpha)},
                           {"first", classificationJson(cls_first, cls_alpha)},
                           {"final", classificationJson(cls_final, cls_alpha)},
                           {"all", classificationJson(cls_all, cls_alpha)}};

  if (image_stats.runs > 0) {
    j["image"] = image_stats.json(claimed_sigma);
    j["image"]["frontend"] = image_frontend;
  }

  writeFileAtomic((fs::path(batch_dir) / "anees.csv").string(), csv);
  writeFileAtomic((fs::path(batch_dir) / "mc_summary.json").string(), j.dump(2) + "\n");
  return j;
}

}  // namespace sim
