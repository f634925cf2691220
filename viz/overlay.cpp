#include "viz/overlay.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace viz {
namespace {

// Coordinates go to OpenCV in fixed point with 4 fractional bits (1/16 px), so markers and
// ellipses keep their sub-pixel positions. OpenCV's pixel centres are at integer coordinates,
// as slambot's.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;
// Anything reaching farther than this outside the image is not drawn: it could not be seen,
// and its fixed-point coordinates would approach the int range.
constexpr double kFarPx = 1e5;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

constexpr FeatureRole kRoles[] = {FeatureRole::Static,    FeatureRole::Moving,      FeatureRole::Candidate,
                                  FeatureRole::Undecided, FeatureRole::KnownTarget, FeatureRole::Lost};

const char* roleLabel(FeatureRole r) {
  switch (r) {
    case FeatureRole::Candidate: return "candidate";
    case FeatureRole::Static: return "static";
    case FeatureRole::Moving: return "moving";
    case FeatureRole::Undecided: return "undecided";
    case FeatureRole::KnownTarget: return "target";
    case FeatureRole::Lost: return "lost";
  }
  return "?";
}

cv::Scalar scalar(FeatureRole r) {
  const std::array<std::uint8_t, 3> c = roleColour(r);
  return cv::Scalar(c[0], c[1], c[2]);  // the buffer is R G B, so channel 0 is red
}

// Within kFarPx of the image and finite (NaN fails every comparison).
bool drawable(const Eigen::Vector2d& p, int width, int height) {
  return p.x() >= -kFarPx && p.x() <= width + kFarPx && p.y() >= -kFarPx && p.y() <= height + kFarPx;
}

cv::Point fixedPoint(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x() * kOne)), static_cast<int>(std::lround(p.y() * kOne)));
}

// The gate contour {x : (x - c)^T S^-1 (x - c) = g^2} as a closed polygon. With
// S = l1 v1 v1^T + l0 v0 v0^T (l1 >= l0 > 0), x(theta) = c + g sqrt(l1) cos(theta) v1 +
// g sqrt(l0) sin(theta) v0. Not cv::ellipse: it rounds the rotation to whole degrees (in
// OpenCV 4.6), 0.7 px at the end of an 80 px semi-axis. Vertices are spaced so that the
// chords stay within 0.1 px of the curve (sag a delta^2 / 8), 16 to 512 of them.
bool gatePolygon(const OverlayFeature& f, int width, int height, std::vector<cv::Point>* pts) {
  if (!f.has_region || !drawable(f.centre, width, height) || !std::isfinite(f.gate_sigma) || f.gate_sigma <= 0.0)
    return false;
  if (!f.S.allFinite()) return false;
  const Eigen::Matrix2d S = 0.5 * (f.S + f.S.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
  const Eigen::Vector2d l = es.eigenvalues();  // ascending
  if (!(l(0) > 0.0)) return false;
  const double a = f.gate_sigma * std::sqrt(l(1)), b = f.gate_sigma * std::sqrt(l(0));
  if (!(a <= kFarPx)) return false;
  const Eigen::Vector2d v1 = es.eigenvectors().col(1), v0 = es.eigenvectors().col(0);
  const double step = std::sqrt(0.8 / std::max(a, 1e-3));
  const int n = std::clamp(static_cast<int>(std::ceil(2.0 * M_PI / step)), 16, 512);
  pts->clear();
  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * M_PI * k / n;
    pts->push_back(fixedPoint(f.centre + a * std::cos(th) * v1 + b * std::sin(th) * v0));
  }
  return true;
}

// The caption in segments, each with its colour: white, then each role's count in the role's
// colour (a legend in the image), then the free text in white.
std::vector<std::pair<std::string, cv::Scalar>> captionParts(const OverlayFrame& fr) {
  std::vector<std::pair<std::string, cv::Scalar>> parts;
  const cv::Scalar white(255, 255, 255);
  char head[64];
  std::snprintf(head, sizeof head, "frame %d  t %.3f s ", fr.frame, fr.t);
  parts.emplace_back(head, white);
  for (FeatureRole r : kRoles) {
    const long n = std::count_if(fr.features.begin(), fr.features.end(),
                                 [r](const OverlayFeature& f) { return f.role == r; });
    parts.emplace_back(std::string(" ") + roleLabel(r) + " " + std::to_string(n), scalar(r));
  }
  if (!fr.caption.empty()) parts.emplace_back("  " + fr.caption, white);
  return parts;
}

// The caption from the top-left corner, on a darkened band.
void drawCaption(cv::Mat& img, const OverlayFrame& fr, double scale) {
  const std::vector<std::pair<std::string, cv::Scalar>> parts = captionParts(fr);
  int baseline = 0;
  const cv::Size line = cv::getTextSize("Ag", kFont, scale, 1, &baseline);
  int total = 0;
  for (const auto& p : parts) total += cv::getTextSize(p.first, kFont, scale, 1, &baseline).width;
  const int pad = 3;
  const cv::Rect band = cv::Rect(0, 0, total + 2 * pad, line.height + baseline + 2 * pad) & cv::Rect(0, 0, img.cols, img.rows);
  if (!band.empty()) {
    cv::Mat roi = img(band);
    roi.convertTo(roi, -1, 0.35);  // darken, keep what is behind faintly visible
  }
  int x = pad;
  for (const auto& p : parts) {
    cv::putText(img, p.first, cv::Point(x, pad + line.height), kFont, scale, p.second, 1, cv::LINE_AA);
    x += cv::getTextSize(p.first, kFont, scale, 1, &baseline).width;
  }
}

}  // namespace

std::array<std::uint8_t, 3> roleColour(FeatureRole role) {
  switch (role) {
    case FeatureRole::Candidate: return {255, 220, 0};
    case FeatureRole::Static: return {0, 220, 0};
    case FeatureRole::Moving: return {255, 40, 40};
    case FeatureRole::Undecided: return {170, 170, 170};
    case FeatureRole::KnownTarget: return {40, 120, 255};
    case FeatureRole::Lost: return {255, 0, 255};
  }
  return {255, 255, 255};
}

std::string captionText(const OverlayFrame& fr) {
  std::string s;
  for (const auto& p : captionParts(fr)) s += p.first;
  return s;
}

std::vector<std::uint8_t> drawOverlay(const OverlayFrame& fr, const OverlayOptions& o) {
  assert(fr.width > 0 && fr.height > 0 && fr.rgb != nullptr);
  const std::size_t bytes = static_cast<std::size_t>(fr.width) * fr.height * 3;
  std::vector<std::uint8_t> out(fr.rgb, fr.rgb + bytes);
  cv::Mat img(fr.height, fr.width, CV_8UC3, out.data());
  const int r = o.marker_radius_px;

  // Ellipses first, so that no ellipse covers another feature's marker.
  std::vector<cv::Point> poly;
  for (const OverlayFeature& f : fr.features)
    if (gatePolygon(f, fr.width, fr.height, &poly))
      cv::polylines(img, poly, true, scalar(f.role), 1, cv::LINE_8, kShift);

  for (const OverlayFeature& f : fr.features) {
    const cv::Scalar c = scalar(f.role);
    const bool at_centre = !f.measured && f.has_region;
    const Eigen::Vector2d p = at_centre ? f.centre : f.uv;
    if (!drawable(p, fr.width, fr.height)) continue;
    if (f.measured) {
      if (o.draw_innovation && f.has_region && drawable(f.centre, fr.width, fr.height))
        cv::line(img, fixedPoint(f.centre), fixedPoint(p), c, 1, cv::LINE_8, kShift);
      cv::line(img, fixedPoint(p - Eigen::Vector2d(r, 0)), fixedPoint(p + Eigen::Vector2d(r, 0)), c, 1, cv::LINE_8, kShift);
      cv::line(img, fixedPoint(p - Eigen::Vector2d(0, r)), fixedPoint(p + Eigen::Vector2d(0, r)), c, 1, cv::LINE_8, kShift);
    } else {
      cv::circle(img, fixedPoint(p), static_cast<int>(r * kOne), c, 1, cv::LINE_8, kShift);
    }
    if (o.draw_ids && f.id >= 0)
      cv::putText(img, std::to_string(f.id),
                  cv::Point(static_cast<int>(std::lround(p.x())) + r + 2, static_cast<int>(std::lround(p.y())) - r - 1),
                  kFont, 0.85 * o.font_scale, c, 1, cv::LINE_AA);
  }

  if (o.draw_caption) drawCaption(img, fr, o.font_scale);
  assert(img.data == out.data());  // drawing never reallocates the wrapped buffer
  return out;
}

}  // namespace viz
