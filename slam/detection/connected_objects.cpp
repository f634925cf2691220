#include "slam/detection/connected_objects.hpp"

#include <algorithm>
#include <cstdint>

namespace slam::detection {

std::vector<DetectedObject> connectedObjects(const LabelImage& mask, const ObjectOptions& options, LabelImage* kept) {
  const int w = mask.width, h = mask.height;
  if (kept) *kept = LabelImage(w, h);
  std::vector<int> component;  // its pixels, when `kept` is asked for
  std::vector<std::uint8_t> seen(mask.pixels(), 0);
  std::vector<int> stack;
  std::vector<DetectedObject> out;
  for (int start = 0; start < w * h; ++start) {
    if (!mask.labels[start] || seen[start]) continue;
    seen[start] = 1;
    stack.assign(1, start);
    component.clear();
    int area = 0, u0 = w, u1 = -1, v0 = h, v1 = -1;
    double su = 0.0, sv = 0.0;
    while (!stack.empty()) {  // flood fill
      const int p = stack.back();
      stack.pop_back();
      const int r = p / w, c = p % w;
      ++area;
      if (kept) component.push_back(p);
      su += c + 0.5;
      sv += r + 0.5;
      u0 = std::min(u0, c), u1 = std::max(u1, c), v0 = std::min(v0, r), v1 = std::max(v1, r);
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          if ((dr == 0 && dc == 0) || (!options.eight_connected && dr != 0 && dc != 0)) continue;
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || rr >= h || cc < 0 || cc >= w) continue;
          const int q = rr * w + cc;
          if (mask.labels[q] && !seen[q]) {
            seen[q] = 1;
            stack.push_back(q);
          }
        }
    }
    if (area < options.min_area_px) continue;
    for (const int p : component) kept->labels[static_cast<std::size_t>(p)] = 1;
    DetectedObject o;
    o.box = Box{static_cast<double>(u0), static_cast<double>(v0), static_cast<double>(u1 - u0 + 1),
                static_cast<double>(v1 - v0 + 1)};
    o.u = su / area;
    o.v = sv / area;
    o.area_px = area;
    out.push_back(o);
  }
  return out;
}

}  // namespace slam::detection
