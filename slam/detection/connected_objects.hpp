#pragma once
// Objects of a foreground mask: its 8-connected components, those of at least a minimum area,
// each with its box, centroid and pixel count, in the raster order of their first pixel.

#include <vector>

#include "slam/detection/box.hpp"
#include "slam/detection/image_u8.hpp"

namespace slam::detection {

struct ObjectOptions {
  int min_area_px = 150;  ///< smaller components are dropped (noise, fragments) [pixels]
  bool eight_connected = true;  ///< 8-neighbourhood (true) or 4-neighbourhood
};

struct DetectedObject {
  Box box;              ///< bounding box of the component's pixels (pixel p covers [p, p+1))
  double u = 0.0;       ///< centroid, column [px] (pixel centres at integer + 0.5)
  double v = 0.0;       ///< centroid, row [px]
  int area_px = 0;      ///< pixels in the component
};

/// The components of `mask` (labels != 0), filtered by area; `kept`, when given, receives the
/// mask of the components kept.
std::vector<DetectedObject> connectedObjects(const LabelImage& mask, const ObjectOptions& options,
                                             LabelImage* kept = nullptr);

}  // namespace slam::detection
