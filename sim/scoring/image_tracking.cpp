#include "sim/scoring/image_tracking.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sim/output_dir.hpp"
#include "sim/simulate_output.hpp"

namespace sim {

namespace {

// Quantile q of sorted v by the nearest rank.
double quantileSorted(const std::vector<double>& v, double q) {
  if (v.empty()) return NAN;
  const double k = std::ceil(q * static_cast<double>(v.size())) - 1.0;
  return v[static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(v.size() - 1)))];
}

nlohmann::json errorJson(std::vector<double> v) {
  if (v.empty()) return nullptr;
  std::sort(v.begin(), v.end());
  double ss = 0.0;
  for (double e : v) ss += e * e;
  return {{"median", quantileSorted(v, 0.5)},
          {"p95", quantileSorted(v, 0.95)},
          {"rms", std::sqrt(ss / static_cast<double>(v.size()))},
          {"max", v.back()},
          {"n", v.size()}};
}

double number(const std::string& s) { return s == "nan" || s == "-nan" ? NAN : std::stod(s); }

constexpr const char* kMeasurementsHeader = "frame,id,u,v,true_u,true_v,error_px,detection,known,mismatch,object";
constexpr const char* kTracksHeader = "id,known,surface,object,x,y,z,first_frame,last_frame,measured,mismatched";

}  // namespace

void ImageTrackingStats::add(const std::vector<ImageMeasurementRecord>& measurements,
                             const std::vector<ImageTrackRecord>& tracks_in, double claimed_sigma) {
  ++runs;
  struct Along {
    int frame = -2;
    Eigen::Vector2d e{0, 0};
    Eigen::Vector2d sum{0, 0};
    double sq = 0.0;
    long long n = 0;
  };
  std::map<int, Along> along;  // per track id: last matched error and sums
  for (const ImageMeasurementRecord& m : measurements) {
    const ImageMeasurementTruth& t = m.truth;
    if (t.detection) {
      ++detections;
      detections_without_truth += t.known ? 0 : 1;
      continue;
    }
    if (!t.known) continue;
    ++tracked;
    error_all.push_back(t.error_px);
    if (t.mismatch) {
      ++mismatches;
      continue;
    }
    error_matched.push_back(t.error_px);
    const Eigen::Vector2d d = t.uv - t.uv_true;
    axis_sq += d.squaredNorm();
    axis_abs.push_back(std::abs(d.x()));
    axis_abs.push_back(std::abs(d.y()));
    outside_3sigma += d.squaredNorm() > 9.0 * claimed_sigma * claimed_sigma ? 1 : 0;
    Along& a = along[t.id];
    if (a.frame == m.frame - 1) {
      lag1_sum += a.e.dot(d);
      lag1_sq0 += a.e.squaredNorm();
      lag1_sq1 += d.squaredNorm();
      lag1_pairs += 2;
    }
    a.frame = m.frame;
    a.e = d;
    a.sum += d;
    a.sq += d.squaredNorm();
    ++a.n;
  }
  for (const auto& [id, a] : along) {
    if (a.n < 2) continue;
    within_track_ss += std::max(0.0, a.sq - a.sum.squaredNorm() / static_cast<double>(a.n));  // >= 0 but for rounding
    within_track_n += 2 * a.n;
  }
  for (const ImageTrackRecord& t : tracks_in) {
    ++tracks;
    track_lengths.push_back(t.truth.last_frame - t.truth.first_frame + 1);
    tracks_with_truth += t.truth.known ? 1 : 0;
    tracks_on_objects += t.truth.object >= 0 ? 1 : 0;
    tracks_with_mismatch += t.truth.mismatched > 0 ? 1 : 0;
  }
}

nlohmann::json ImageTrackingStats::json(double claimed_sigma) const {
  const long long ok = static_cast<long long>(error_matched.size());
  nlohmann::json j;
  j["runs"] = runs;
  j["claimed_sigma_px"] = claimed_sigma;
  j["measurements"] = {{"detections", detections}, {"detections_without_truth", detections_without_truth},
                       {"tracked", tracked}};
  j["mismatch"] = {{"count", mismatches},
                   {"rate", tracked ? nanToNull(static_cast<double>(mismatches) / static_cast<double>(tracked)) : nullptr},
                   {"definition", "the tracked pixel shows another surface, or a surface point more than 5 cm from "
                                  "the track's point"}};
  j["error_px"] = {{"all_tracked", errorJson(error_all)}, {"matched", errorJson(error_matched)}};
  std::vector<double> a = axis_abs;
  std::sort(a.begin(), a.end());
  j["sigma_per_axis_px"] = {
      {"rms", ok ? nanToNull(std::sqrt(axis_sq / (2.0 * static_cast<double>(ok)))) : nullptr},
      {"robust", a.empty() ? nullptr : nanToNull(1.4826 * quantileSorted(a, 0.5))},
      {"outside_claimed_3sigma", ok ? nanToNull(static_cast<double>(outside_3sigma) / static_cast<double>(ok)) : nullptr},
      {"within_track", within_track_n ? nanToNull(std::sqrt(within_track_ss / static_cast<double>(within_track_n)))
                                      : nullptr}};
  // A white-noise error would have lag-1 autocorrelation 0; a front end's error is mostly a
  // slowly changing offset of each track (docs/image-mode.md).
  j["error_lag1_autocorrelation"] =
      lag1_pairs ? nanToNull(lag1_sum / std::sqrt(lag1_sq0 * lag1_sq1)) : nlohmann::json(nullptr);
  std::vector<double> l = track_lengths;
  std::sort(l.begin(), l.end());
  double mean = 0.0;
  for (double x : l) mean += x / static_cast<double>(l.size());
  j["tracks"] = {{"count", tracks},
                 {"with_truth", tracks_with_truth},
                 {"on_moving_objects", tracks_on_objects},
                 {"with_a_mismatch", tracks_with_mismatch},
                 {"length_frames", l.empty() ? nlohmann::json(nullptr)
                                             : nlohmann::json({{"mean", mean},
                                                               {"median", quantileSorted(l, 0.5)},
                                                               {"p90", quantileSorted(l, 0.9)},
                                                               {"max", l.back()}})}};
  return j;
}

std::string imageMeasurementsCsv(const std::vector<ImageMeasurementRecord>& m) {
  std::string out = std::string(kMeasurementsHeader) + "\n";
  char buf[256];
  for (const ImageMeasurementRecord& r : m) {
    const ImageMeasurementTruth& t = r.truth;
    std::snprintf(buf, sizeof buf, "%d,%d,%.6f,%.6f,%.6f,%.6f,%.9g,%d,%d,%d,%d\n", r.frame, t.id, t.uv.x(), t.uv.y(),
                  t.known ? t.uv_true.x() : NAN, t.known ? t.uv_true.y() : NAN, t.error_px, t.detection ? 1 : 0,
                  t.known ? 1 : 0, t.mismatch ? 1 : 0, t.object);
    out += buf;
  }
  return out;
}

std::string imageTracksCsv(const std::vector<ImageTrackRecord>& tracks) {
  std::string out = std::string(kTracksHeader) + "\n";
  char buf[256];
  for (const ImageTrackRecord& r : tracks) {
    const ImageTrackTruth& t = r.truth;
    std::snprintf(buf, sizeof buf, "%d,%d,%d,%d,%.9g,%.9g,%.9g,%d,%d,%d,%d\n", r.id, t.known ? 1 : 0, t.surface,
                  t.object, t.p.x(), t.p.y(), t.p.z(), t.first_frame, t.last_frame, t.measured, t.mismatched);
    out += buf;
  }
  return out;
}

std::vector<ImageMeasurementRecord> readImageMeasurementsCsv(const std::string& path) {
  std::vector<ImageMeasurementRecord> out;
  for (const CsvRow& row : readCsvRows(path, 11, "image_measurements.csv")) {
    const std::vector<std::string>& v = row.cells;
    try {
      ImageMeasurementRecord r;
      r.frame = std::stoi(v[0]);
      r.truth.id = std::stoi(v[1]);
      r.truth.uv = Eigen::Vector2d(number(v[2]), number(v[3]));
      r.truth.uv_true = Eigen::Vector2d(number(v[4]), number(v[5]));
      r.truth.error_px = number(v[6]);
      r.truth.detection = v[7] == "1";
      r.truth.known = v[8] == "1";
      r.truth.mismatch = v[9] == "1";
      r.truth.object = std::stoi(v[10]);
      out.push_back(r);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(row.line) + ": malformed row (expected " +
                               kMeasurementsHeader + ")");
    }
  }
  return out;
}

std::vector<ImageTrackRecord> readImageTracksCsv(const std::string& path) {
  std::vector<ImageTrackRecord> out;
  for (const CsvRow& row : readCsvRows(path, 11, "image_tracks.csv")) {
    const std::vector<std::string>& v = row.cells;
    try {
      ImageTrackRecord r;
      r.id = std::stoi(v[0]);
      r.truth.known = v[1] == "1";
      r.truth.surface = std::stoi(v[2]);
      r.truth.object = std::stoi(v[3]);
      r.truth.p = Eigen::Vector3d(number(v[4]), number(v[5]), number(v[6]));
      r.truth.first_frame = std::stoi(v[7]);
      r.truth.last_frame = std::stoi(v[8]);
      r.truth.measured = std::stoi(v[9]);
      r.truth.mismatched = std::stoi(v[10]);
      out.push_back(r);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(row.line) + ": malformed row (expected " + kTracksHeader + ")");
    }
  }
  return out;
}

}  // namespace sim
