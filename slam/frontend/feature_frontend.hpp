#pragma once
// slam::FrontEnd: the image feature front end. Detects Shi-Tomasi corners in free regions of
// a grid, saves an 11 x 11 template of each, and tracks them from frame to frame either by
// active search (normalised cross-correlation of the template over the pixels inside the
// filter's predicted n-sigma innovation ellipse, sub-pixel peak by a quadratic fit) or by
// pyramidal KLT from the previous frame. Measurements carry the front end's own ids; no truth
// is used. OpenCV stays inside the .cpp. docs/frontend.md.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "slam/core/frame.hpp"
#include "slam/core/gray_image.hpp"

namespace slam {

/// How tracked features are found in a new frame.
enum class SearchMethod {
  kActive,  ///< NCC of the saved template inside the predicted ellipse (or a default window)
  kKlt,     ///< pyramidal Lucas-Kanade from the previous frame (cv::calcOpticalFlowPyrLK)
};

/// How new features are detected in the free cells.
enum class Detector {
  kShiTomasi,  ///< minimum eigenvalue of the structure tensor (cv::goodFeaturesToTrack), MonoSLAM's choice
  kFast,       ///< FAST-9 segment test with non-maximum suppression (cv::FAST), ranked by its score
  kOrb,        ///< ORB's oriented FAST over an 8-level pyramid, ranked by the Harris response (cv::ORB)
};

struct FrontEndOptions {
  SearchMethod method = SearchMethod::kActive;  ///< tracker; active search is the MonoSLAM way
  int max_features = 100;            ///< most live tracks kept; detection stops there; typical 50-200
  bool detect_in_track = true;       ///< track() also detects new features in free cells (else call detectNew)

  // Detection.
  Detector detector = Detector::kShiTomasi;  ///< corner detector; the rest of the front end is the same
  int fast_threshold = 20;           ///< FAST and ORB: intensity difference of the segment test [grey levels]; typical 10-40
  int grid_cols = 8;                 ///< free-region grid columns; detect only in cells with no live track; typical 8
  int grid_rows = 6;                 ///< free-region grid rows; typical 6
  int max_new_per_cell = 1;          ///< new features per free cell and call; typical 1-2
  double quality_level = 0.01;       ///< Shi-Tomasi: minimum eigenvalue relative to the image's best corner [0, 1]; typical 0.01
  double min_distance_px = 10.0;     ///< least distance between features (new and live) [px]; typical 8-15
  int block_size = 3;                ///< Shi-Tomasi: structure-tensor window [px]; typical 3-5
  int border_px = 8;                 ///< no detection closer than this to the image edge [px]; >= patch_size / 2 + 1

  // Active search.
  int patch_size = 11;               ///< template side [px], odd; 11 as in MonoSLAM
  double ncc_threshold = 0.8;        ///< least NCC of a match in [-1, 1]; typical 0.7-0.9
  double gate_sigma = 3.0;           ///< search inside d^T S^-1 d <= gate_sigma^2; typical 3
  double default_search_radius_px = 10.0;  ///< window radius for a track with no prediction [px]; typical 5-20
  double max_search_radius_px = 40.0;      ///< the ellipse's bounding box is clipped to this half-side [px]
  bool warp_template = true;         ///< warp the template by SearchRegion::A when it is not the identity

  // KLT.
  int klt_window_px = 21;            ///< KLT window side [px]; typical 15-31
  int klt_levels = 3;                ///< pyramid levels above the image; typical 2-4
  double klt_fb_max_px = 0.5;        ///< forward-backward check: drop if the backward track misses by more [px]; <= 0 off

  // Output.
  double pixel_sigma_px = 0.5;       ///< sigma per axis each measurement claims [px]; typical 0.5-1
};

/// Where the estimator expects a feature: the predicted measurement and its innovation
/// covariance (H P H^T + R). Optionally the predicted local affine change of the view since
/// the template was saved: a small offset d around the feature in the first image appears
/// as A d in the current one (e.g. from the homography of the feature's local plane).
struct SearchRegion {
  int id = -1;                                          ///< front-end id of the feature
  Eigen::Vector2d centre{0, 0};                         ///< predicted pixel [px]
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();      ///< innovation covariance [px^2], positive definite
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();      ///< predicted view change (template warp)
};

/// A feature the front end follows.
struct FeatureTrack {
  int id = -1;                       ///< front-end id, increasing from 0 in order of detection
  Eigen::Vector2d uv{0, 0};          ///< last measured pixel [px]
  Eigen::Vector2d uv_first{0, 0};    ///< pixel where it was detected [px]
  int first_frame = 0;               ///< frame index of its detection
  int last_frame = 0;                ///< frame index of its last measurement
  double score = 0.0;                ///< last NCC (active search) or 1 - error / 255 (KLT)
};

/// Result of searching one template in one image (exposed for tests and tools).
struct NccMatch {
  bool found = false;                ///< a candidate above the threshold inside the region
  Eigen::Vector2d uv{0, 0};          ///< sub-pixel position of the peak [px]
  Eigen::Vector2i uv_int{0, 0};      ///< integer pixel of the peak [px]
  double score = -1.0;               ///< NCC at the integer peak
  int candidates = 0;                ///< pixels inside the ellipse that were scored
};

/// NCC search of a square grey `patch` (side odd, patch_side^2 bytes, row-major) in `img`
/// over the integer pixels c with (c - centre)^T S^-1 (c - centre) <= gate_sigma^2 (clipped to
/// a box of half-side max_radius_px), then the peak refined by a quadratic fit to the 3 x 3
/// NCC values around it. Pixels whose patch would leave the image are not candidates.
NccMatch searchNcc(const GrayImage& img, const std::vector<std::uint8_t>& patch, int patch_side,
                   const Eigen::Vector2d& centre, const Eigen::Matrix2d& S, double gate_sigma,
                   double max_radius_px, double ncc_threshold);

/// Sub-pixel offset of the peak of a 3 x 3 grid of scores s[row][col] (centre s[1][1] the
/// integer maximum): the maximum of the least-squares quadratic, -H^-1 g with
/// g = ((s12 - s10)/2, (s21 - s01)/2), H = [s10 - 2 s11 + s12, (s22 - s20 - s02 + s00)/4 ; .,
/// s01 - 2 s11 + s21]; per-axis parabolas if H is not negative definite. Clamped to [-1, 1].
Eigen::Vector2d quadraticPeakOffset(const double s[3][3]);

class FrontEnd {
 public:
  explicit FrontEnd(const FrontEndOptions& options = {});
  ~FrontEnd();
  FrontEnd(FrontEnd&&) noexcept;
  FrontEnd& operator=(FrontEnd&&) noexcept;

  /// Track the live features into `img` and (if options.detect_in_track) detect new ones in
  /// free cells. Active search: a feature with a prediction is searched in its ellipse, one
  /// without in a default window around its last position; KLT uses the prediction centres
  /// as initial guesses. Lost features are dropped. Returns the measurements of this frame,
  /// sorted by id (new features have the largest ids).
  Frame track(const GrayImage& img, int frame_index, double t, const std::vector<SearchRegion>& predictions = {});

  /// Detect new features in cells of the grid with no live track, on the image of the last
  /// track() call (or `img` given here, then it is the reference of the next frame); at most
  /// max_new (negative: up to options.max_features live tracks).
  std::vector<FeatureMeasurement> detectNew(const GrayImage& img, int frame_index, int max_new = -1);

  /// Forget a feature (the estimator deleted it).
  void drop(int id);

  /// The live tracks, sorted by id.
  const std::vector<FeatureTrack>& tracks() const;
  /// The saved template of a live track (patch_size^2 bytes), nullptr if unknown.
  const std::vector<std::uint8_t>* patch(int id) const;
  const FrontEndOptions& options() const { return options_; }

  /// Grid cell of a pixel (row-major index), for callers that want to see the free regions.
  int cellOf(const Eigen::Vector2d& uv, int width, int height) const;

 private:
  struct Impl;
  FrontEndOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace slam
