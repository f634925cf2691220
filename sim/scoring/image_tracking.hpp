#pragma once
// Scores of the image front end against truth (image mode, `sensor: image`): per
// measurement the error against the true projection of its track's point and whether it is
// a mismatch, per track its length; over one run or many pooled, the error quantiles (all
// tracked measurements and the matched ones), the mismatch rate, the per-axis sd of the
// matched errors (RMS and robust) from which the filter's pixel sd is set, and the track
// lengths (docs/image-mode.md). The CSV files image_measurements.csv and image_tracks.csv
// (docs/output-formats.md) are written and read back here.

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sim {

/// A tracked pixel counts as a mismatch when the surface it shows is not the track's, or
/// its surface point lies farther than this from the track's point [m].
constexpr double kMismatchDistance = 0.05;

/// What a track is, fixed at its detection.
struct ImageTrackTruth {
  bool known = false;           ///< the detected pixel showed a surface (false: background)
  int surface = -1;             ///< render surface id (render::kGroundSurface, staticSurface(i), objectSurface(k))
  int object = -1;              ///< moving object index, -1 for a static surface
  Eigen::Vector3d p{0, 0, 0};   ///< the point: world frame (static) or the object's frame [m]
  int first_frame = 0;
  int last_frame = 0;           ///< last frame it was measured in
  int measured = 0;             ///< frames it was measured in (detection included)
  int mismatched = 0;           ///< of those after the detection, mismatches
};

/// Truth of one front-end measurement of the current frame.
struct ImageMeasurementTruth {
  int id = -1;                  ///< feature id (kImageFeatureIdBase + front-end id)
  Eigen::Vector2d uv{0, 0};     ///< measured pixel [px]
  bool detection = false;       ///< the track's first measurement
  bool known = false;           ///< the track has a truth (ImageTrackTruth::known)
  Eigen::Vector2d uv_true{0, 0};  ///< true projection of the track's point now [px]
  double error_px = NAN;        ///< |uv - uv_true| [px] (NaN without truth)
  bool mismatch = false;        ///< shows another surface or a point > kMismatchDistance away
  int object = -1;              ///< the track's moving object, -1 static
};

/// One front-end measurement of an image-mode run with its truth (image_measurements.csv).
struct ImageMeasurementRecord {
  int frame = 0;
  ImageMeasurementTruth truth;
};

/// A finished or live front-end track of an image-mode run (track statistics).
struct ImageTrackRecord {
  int id = -1;
  ImageTrackTruth truth;
};

/// Pooled figures of one or more runs.
struct ImageTrackingStats {
  long long detections = 0, detections_without_truth = 0, tracked = 0, mismatches = 0, outside_3sigma = 0;
  std::vector<double> error_all, error_matched, axis_abs;  ///< [px]
  double axis_sq = 0.0;          ///< sum of squared per-axis matched errors [px^2]
  long long tracks = 0, tracks_with_truth = 0, tracks_on_objects = 0, tracks_with_mismatch = 0;
  std::vector<double> track_lengths;  ///< last - first frame + 1 [frames]
  int runs = 0;

  /// Add one run's records; claimed_sigma is the sd the front end claims [px] (the share of
  /// matched errors outside its 3-sigma circle is counted against it).
  void add(const std::vector<ImageMeasurementRecord>& measurements, const std::vector<ImageTrackRecord>& tracks,
           double claimed_sigma);
  /// The "image" section of summary.json / mc_summary.json.
  nlohmann::json json(double claimed_sigma) const;
};

/// image_measurements.csv and image_tracks.csv: header line, one row per record.
std::string imageMeasurementsCsv(const std::vector<ImageMeasurementRecord>& m);
std::string imageTracksCsv(const std::vector<ImageTrackRecord>& t);
/// Read them back; std::runtime_error naming the file and line for a malformed file.
std::vector<ImageMeasurementRecord> readImageMeasurementsCsv(const std::string& path);
std::vector<ImageTrackRecord> readImageTracksCsv(const std::string& path);

}  // namespace sim
