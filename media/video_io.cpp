// Video files for the media plugin, through OpenCV's videoio: Motion-JPEG AVI written by
// OpenCV's own encoder (cv::CAP_OPENCV_MJPEG, no FFmpeg), and files read with FFmpeg.
#include "media/video_io.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace render {

namespace {

class MjpegSink final : public VideoSink {
 public:
  MjpegSink(int width, int height) : width_(width), height_(height) {}
  bool open(const std::string& path, double fps, int jpeg_quality) {
    if (!writer_.open(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                      cv::Size(width_, height_), true))
      return false;
    writer_.set(cv::VIDEOWRITER_PROP_QUALITY, jpeg_quality);
    return true;
  }
  void write(const std::uint8_t* rgb) override {
    const cv::Mat in(height_, width_, CV_8UC3, const_cast<std::uint8_t*>(rgb));
    cv::cvtColor(in, bgr_, cv::COLOR_RGB2BGR);  // OpenCV's writers take B G R
    writer_.write(bgr_);
  }
  void release() override { writer_.release(); }

 private:
  int width_, height_;
  cv::VideoWriter writer_;
  cv::Mat bgr_;  // reused conversion buffer
};

class FfmpegSource final : public VideoSource {
 public:
  bool open(const std::string& path) { return cap_.open(path, cv::CAP_FFMPEG) && cap_.isOpened(); }
  bool read(std::vector<std::uint8_t>* bgr, int* width, int* height) override {
    if (!cap_.read(frame_) || frame_.empty()) return false;
    cv::Mat c = frame_;
    if (c.type() != CV_8UC3) {
      if (c.channels() == 1) cv::cvtColor(frame_, c, cv::COLOR_GRAY2BGR);
      else if (c.channels() == 4) cv::cvtColor(frame_, c, cv::COLOR_BGRA2BGR);
      c.convertTo(c, CV_8UC3);
    }
    if (!c.isContinuous()) c = c.clone();
    *width = c.cols;
    *height = c.rows;
    bgr->assign(c.data, c.data + c.total() * 3);
    return true;
  }
  int declaredFrames() const override { return static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_COUNT)); }
  double fps() const override { return cap_.get(cv::CAP_PROP_FPS); }

 private:
  mutable cv::VideoCapture cap_;
  cv::Mat frame_;
};

}  // namespace

std::unique_ptr<VideoSink> openMjpegWriter(const std::string& path, int width, int height, double fps, int jpeg_quality) {
  auto s = std::make_unique<MjpegSink>(width, height);
  if (!s->open(path, fps, jpeg_quality)) return nullptr;
  return s;
}

std::unique_ptr<VideoSource> openFfmpegReader(const std::string& path) {
  auto s = std::make_unique<FfmpegSource>();
  if (!s->open(path)) return nullptr;
  return s;
}

}  // namespace render
