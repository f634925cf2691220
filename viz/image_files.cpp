#include "viz/image_files.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace viz {

namespace {

void writePng(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace

void writeRgbPng(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  // OpenCV's codecs take B G R.
  const cv::Mat in(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  cv::Mat bgr;
  cv::cvtColor(in, bgr, cv::COLOR_RGB2BGR);
  writePng(path, bgr);
}

void writeGray8Png(const std::string& path, int width, int height, const std::uint8_t* values) {
  writePng(path, cv::Mat(height, width, CV_8UC1, const_cast<std::uint8_t*>(values)));
}

void writeGray16Png(const std::string& path, int width, int height, const std::uint16_t* values) {
  writePng(path, cv::Mat(height, width, CV_16UC1, const_cast<std::uint16_t*>(values)));
}

}  // namespace viz
