// PNG encoding for the media plugin: cv::imwrite with its default PNG settings (the bytes
// viz::write*Png promise, docs/rendering.md). Channels in R G B order are swapped to the
// B G R that OpenCV's codecs take.
#include "media/image_codecs.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace render {

void writePngFile(const std::string& path, int width, int height, int channels, int bytes_per_sample,
                  const void* data) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) || (bytes_per_sample != 1 && bytes_per_sample != 2))
    throw std::invalid_argument("cannot write " + path + ": image " + std::to_string(width) + " x " +
                                std::to_string(height) + " with " + std::to_string(channels) + " channels of " +
                                std::to_string(bytes_per_sample) + " bytes (expected positive sizes, 1 or 3 channels, 1 or 2 bytes)");
  const int type = CV_MAKETYPE(bytes_per_sample == 1 ? CV_8U : CV_16U, channels);
  const cv::Mat in(height, width, type, const_cast<void*>(data));
  cv::Mat image = in;
  if (channels == 3) cv::cvtColor(in, image, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace render
