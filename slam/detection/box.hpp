#pragma once
// An axis-aligned image box in the MOTChallenge convention (top-left corner, width, height, in
// pixels) and the intersection over union of two boxes.

#include <algorithm>

namespace slam::detection {

struct Box {
  double x = 0.0;  ///< left [px]
  double y = 0.0;  ///< top [px]
  double w = 0.0;  ///< width [px]
  double h = 0.0;  ///< height [px]
  double cx() const { return x + 0.5 * w; }
  double cy() const { return y + 0.5 * h; }
};

/// Area of the intersection over the area of the union; 0 for disjoint or empty boxes.
inline double iou(const Box& a, const Box& b) {
  const double iw = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x);
  const double ih = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
  if (iw <= 0.0 || ih <= 0.0) return 0.0;
  const double inter = iw * ih;
  const double uni = a.w * a.h + b.w * b.h - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

}  // namespace slam::detection
