#pragma once
// Shared by the detection tests: the real video beside the checkout and cv::Mat conversion.
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "slam/detection/image_u8.hpp"

namespace detection_test {

inline const std::string kVideo = SLAMBOT_SOURCE_DIR "/../shared/external/video/vtest.avi";
inline const std::string kGroundTruth = SLAMBOT_SOURCE_DIR "/../shared/external/video/PETS09-S2L1_gt.txt";

inline bool videoPresent() { return std::filesystem::exists(kVideo) && std::filesystem::exists(kGroundTruth); }

inline slam::detection::ImageU8 fromMat(const cv::Mat& m) {
  slam::detection::ImageU8 img(m.cols, m.rows, m.channels());
  const std::size_t row = static_cast<std::size_t>(m.cols) * m.channels();
  for (int r = 0; r < m.rows; ++r) std::memcpy(&img.data[r * row], m.ptr(r), row);
  return img;
}

}  // namespace detection_test
