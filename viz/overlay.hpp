#pragma once
// viz::drawOverlay: an RGB image with the estimator's view of its features drawn on it: a
// marker per feature coloured by its role, the gate ellipse of its active search and a
// caption. For `slambot render --video` and image-mode runs; OpenCV stays inside the .cpp.
// Legend and conventions: docs/rendering.md, "Overlays and video".

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace viz {

/// What the estimator currently makes of a feature; decides its colour.
enum class FeatureRole {
  Candidate,    ///< detected, not yet initialised in any filter (yellow)
  Static,       ///< mapped: a landmark of the SLAM map (green)
  Moving,       ///< tracked: followed by a moving-object tracker (red)
  Undecided,    ///< in a filter, the classifier has not decided static or moving yet (grey)
  KnownTarget,  ///< a feature of the known target that fixes the scale (blue)
  Lost,         ///< predicted but not found this frame, about to be dropped (magenta)
};

/// One feature to draw. Pixel coordinates as everywhere in slambot: u right, v down, pixel
/// centres at integer coordinates, (0, 0) the centre of the top-left pixel.
struct OverlayFeature {
  int id = -1;                                  ///< the feature's id, drawn as text when >= 0
  Eigen::Vector2d uv = Eigen::Vector2d::Zero(); ///< measured position [px]; where the marker goes when not measured and no region
  bool measured = false;                        ///< found this frame: a cross at uv; else a hollow circle at the prediction
  FeatureRole role = FeatureRole::Candidate;    ///< colour
  bool has_region = false;                      ///< centre and S below are set (active search gave a region)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< predicted measurement h [px]
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();   ///< innovation covariance H P H^T + R [px^2], symmetric positive definite
  double gate_sigma = 3.0;                      ///< the ellipse is (x - centre)^T S^-1 (x - centre) = gate_sigma^2; typical 3
};

/// One image and what to draw on it.
struct OverlayFrame {
  int width = 0;                     ///< [px]
  int height = 0;                    ///< [px]
  const std::uint8_t* rgb = nullptr; ///< width * height * 3 bytes, R G B per pixel, row 0 the top (v = 0); not owned
  int frame = 0;                     ///< frame index, shown in the caption
  double t = 0.0;                    ///< time [s], shown in the caption
  std::vector<OverlayFeature> features;
  std::string caption;               ///< free text appended to the caption line (scenario name, say); may be empty
};

struct OverlayOptions {
  bool draw_ids = true;           ///< each feature's id as small text beside its marker
  bool draw_caption = true;       ///< the caption line in the top-left corner
  bool draw_innovation = true;    ///< a line from the predicted centre to a measured uv (the innovation)
  int marker_radius_px = 4;       ///< arm of the cross, radius of the hollow circle [px]; typical 3-6
  double font_scale = 0.4;        ///< OpenCV Hershey simplex scale of the caption and ids; 0.4 is about 9 px high
};

/// The colour of a role, R G B; the legend in docs/rendering.md.
std::array<std::uint8_t, 3> roleColour(FeatureRole role);

/// "frame <frame>  t <t> s  static <n> moving <n> candidate <n> undecided <n> target <n>
/// lost <n>  <caption>": the caption line drawOverlay writes.
std::string captionText(const OverlayFrame& frame);

/// A copy of frame.rgb (same size, RGB) with the features and the caption drawn on it.
/// Everything is clipped at the image border; features or ellipses with non-finite values, or
/// reaching farther than 1e5 px from the image, are left out, as are ellipses whose S is not
/// positive definite.
std::vector<std::uint8_t> drawOverlay(const OverlayFrame& frame, const OverlayOptions& options = {});

}  // namespace viz
