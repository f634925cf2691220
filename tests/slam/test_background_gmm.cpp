// The per-pixel Gaussian-mixture background model against OpenCV's BackgroundSubtractorMOG2 on
// the real static-camera video (PETS 2009 S2.L1 view 1), in colour and in grey, and its data
// costs against its own mask.
#include <catch2/catch.hpp>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>

#include "slam/detection/background_gmm.hpp"
#include "tests/slam/detection_test_util.hpp"

using namespace slam::detection;

namespace {

struct Agreement {
  double pixels = 0, same = 0, ours_fg = 0, mog2_fg = 0;
  double worst_frame = 1.0;
};

// MOG2 marks shadows 127; they are background in our mask.
Agreement compareWithMog2(int frames, bool grey, bool shadows) {
  cv::VideoCapture cap(detection_test::kVideo);
  REQUIRE(cap.isOpened());
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2(500, 16.0, shadows);
  GmmOptions o;
  o.detect_shadows = shadows;
  BackgroundGmm gmm(o);
  Agreement a;
  cv::Mat frame, g, ref;
  for (int f = 0; f < frames; ++f) {
    REQUIRE(cap.read(frame));
    if (grey) cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
    const cv::Mat& in = grey ? g : frame;
    mog2->apply(in, ref);
    BackgroundCosts costs;
    const LabelImage ours = gmm.apply(detection_test::fromMat(in), &costs);
    double same = 0;
    for (int r = 0; r < ref.rows; ++r)
      for (int c = 0; c < ref.cols; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * ref.cols + c;
        const bool m = ref.at<std::uint8_t>(r, c) == 255, o = ours.labels[p] != 0;
        same += m == o;
        a.ours_fg += o;
        a.mog2_fg += m;
        // The cost is on the mask's side of the foreground cost, pixel by pixel.
        if (o != (costs.background[p] > costs.foreground)) FAIL("cost and mask disagree at frame " << f << " pixel " << p);
      }
    a.same += same;
    a.pixels += ref.total();
    a.worst_frame = std::min(a.worst_frame, same / ref.total());
  }
  return a;
}

}  // namespace

void checkAgreement(int frames, bool grey, bool shadows) {
  const Agreement a = compareWithMog2(frames, grey, shadows);
  const double rate = a.same / a.pixels;
  INFO(std::fixed << std::setprecision(0) << (grey ? "grey" : "colour") << (shadows ? " with" : " without")
                  << " shadows, " << frames << " frames: " << a.pixels - a.same << " pixels differ of " << a.pixels
                  << ", worst frame " << std::setprecision(7) << a.worst_frame << ", foreground pixels ours "
                  << std::setprecision(0) << a.ours_fg << " MOG2 " << a.mog2_fg);
  CHECK(a.mog2_fg > 1e5);  // the comparison sees real foreground
  CHECK(rate >= 0.99999);
  CHECK(a.worst_frame >= 0.9999);
}

TEST_CASE("GMM background model agrees with OpenCV MOG2 on vtest.avi", "[unit][detection]") {
  if (!detection_test::videoPresent()) {
    WARN("shared/external/video not found beside the checkout; test not run");
    return;
  }
  // 40 frames (4 s of video, people walking through from the first frame), in the three settings.
  checkAgreement(40, false, true);
  checkAgreement(40, false, false);
  checkAgreement(40, true, true);
}

TEST_CASE("GMM background model agrees with OpenCV MOG2 over the whole of vtest.avi", "[slow][detection]") {
  if (!detection_test::videoPresent()) {
    WARN("shared/external/video not found beside the checkout; test not run");
    return;
  }
  checkAgreement(795, false, true);
}

TEST_CASE("GMM background model: a still scene becomes background, a new object foreground", "[unit][detection]") {
  ImageU8 img(8, 6, 1);
  for (auto& v : img.data) v = 100;
  BackgroundGmm gmm;
  LabelImage m;
  for (int f = 0; f < 30; ++f) m = gmm.apply(img);
  for (auto l : m.labels) REQUIRE(l == 0);
  img.data[3 * 8 + 4] = 200;  // a bright pixel appears
  BackgroundCosts costs;
  m = gmm.apply(img, &costs);
  CHECK(m.labels[3 * 8 + 4] == 1);
  CHECK(m.labels[0] == 0);
  CHECK(costs.background[3 * 8 + 4] > costs.foreground);
  CHECK(costs.background[0] < costs.foreground);
  CHECK(costs.foreground == Approx(8.0f));
  CHECK_THROWS_AS(gmm.apply(ImageU8(4, 4, 2)), std::invalid_argument);
}
