// `slambot segment`: a short synthetic video (a bright square crossing a grey, lightly noisy
// background, written with OpenCV's Motion-JPEG writer) runs to its files (with --video, the
// overlay video too) with the square found and tracked, the same run gives the same files, and bad input (missing, undecodable video; a
// malformed ground-truth line) is refused by name with exit 2 and nothing written.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "slam/util/rng.hpp"
#include "tests/support/command.hpp"
#include "tests/support/files.hpp"

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result run(const std::string& args) { return slambot_test::runSlambot("segment " + args); }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_segment_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// 60 frames of 160 x 120 at 10 fps: a 20 x 30 white box moving right 4 px a frame from x = 5,
// from frame 31 on (the background is learnt first; at MOG2's early learning rate 1/(2n) a box
// that stayed longer on the same pixels would start to become background there). Ground truth
// in MOTChallenge format.
void writeVideo(const fs::path& dir) {
  cv::VideoWriter w((dir / "square.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(160, 120));
  REQUIRE(w.isOpened());
  std::ofstream gt(dir / "gt.txt");
  slam::Rng rng(5);
  for (int f = 1; f <= 60; ++f) {
    cv::Mat m(120, 160, CV_8UC3);
    for (int r = 0; r < 120; ++r)
      for (int c = 0; c < 160; ++c) {
        const auto v = static_cast<std::uint8_t>(90 + static_cast<int>(rng.normal(0.0, 2.0)));
        m.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
      }
    if (f >= 31) {
      const int x = 5 + 4 * (f - 31);
      cv::rectangle(m, cv::Rect(x, 40, 20, 30), cv::Scalar(240, 240, 240), cv::FILLED);
      gt << f << ",1," << x << ",40,20,30,1,-1,-1,-1\n";
    }
    w.write(m);
  }
}

}  // namespace

TEST_CASE("slambot segment writes masks, boxes, tracks and scores of a synthetic video", "[scenario][detection]") {
  const fs::path dir = scratch("ok");
  writeVideo(dir);
  const std::string base = (dir / "square.avi").string() + " --gt " + (dir / "gt.txt").string() + " --min-area 50";
  const Result r = run(base + " --video --out " + (dir / "out").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  {  // the overlay video: one frame per input frame, at the input's size
    cv::VideoCapture v((dir / "out/overlay.avi").string());
    REQUIRE(v.isOpened());
    int n = 0;
    for (cv::Mat m; v.read(m); ++n) CHECK(m.cols == 160);
    CHECK(n == 60);
  }
  for (const char* f : {"detections.txt", "tracks.txt", "scores.json", "masks/000001.png", "masks/000060.png"})
    CHECK(fs::exists(dir / "out" / f));
  const cv::Mat mask = cv::imread((dir / "out/masks/000050.png").string(), cv::IMREAD_UNCHANGED);
  REQUIRE(mask.rows == 120);
  CHECK(mask.at<std::uint8_t>(55, 5 + 4 * 19 + 10) == 255);  // inside the square at frame 50
  CHECK(mask.at<std::uint8_t>(10, 10) == 0);
  const nlohmann::json j = nlohmann::json::parse(slambot_test::slurp(dir / "out/scores.json"));
  CHECK(j["frames"] == 60);
  const auto& det = j["scores"]["detections"]["detection"];
  const auto& trk = j["scores"]["tracks"];
  // 30 truth boxes; the square is found in nearly all of them and followed by one track.
  CHECK(det["recall"].get<double>() >= 0.9);
  CHECK(det["precision"].get<double>() >= 0.9);
  CHECK(trk["clear_mot"]["mota"].get<double>() >= 0.8);
  CHECK(trk["clear_mot"]["id_switches"] == 0);
  CHECK(trk["identity"]["idf1"].get<double>() >= 0.85);
  // The same input gives the same files.
  REQUIRE(run(base + " --out " + (dir / "again").string()).code == 0);
  for (const char* f : {"detections.txt", "tracks.txt", "masks/000050.png"})
    CHECK(slambot_test::slurp(dir / "out" / f) == slambot_test::slurp(dir / "again" / f));
  fs::remove_all(dir);
}

TEST_CASE("slambot segment refuses bad input by name with exit 2 and writes nothing", "[unit][detection]") {
  const fs::path dir = scratch("bad");
  writeVideo(dir);
  const std::string video = (dir / "square.avi").string(), out = (dir / "out").string();
  {  // missing video
    const Result r = run((dir / "missing.avi").string() + " --out " + out);
    CHECK(r.code == 2);
    CHECK(r.out.find("missing.avi: cannot open it as a video") != std::string::npos);
  }
  {  // a file that is no video
    std::ofstream(dir / "text.avi") << "this is not a video\n";
    const Result r = run((dir / "text.avi").string() + " --out " + out);
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("text.avi") != std::string::npos);
  }
  {  // a malformed ground-truth line
    std::ofstream(dir / "bad_gt.txt") << "1,1,10,40,20,30,1,-1,-1,-1\n2,1,13,forty,20,30,1,-1,-1,-1\n";
    const Result r = run(video + " --gt " + (dir / "bad_gt.txt").string() + " --out " + out);
    CHECK(r.code == 2);
    CHECK(r.out.find("bad_gt.txt:2: field 4 (y): expected a number, found 'forty'") != std::string::npos);
  }
  {  // a truncated video: it opens but its declared frames cannot all be decoded
    const std::string bytes = slambot_test::slurp(video);
    std::ofstream(dir / "cut.avi", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    const Result r = run((dir / "cut.avi").string() + " --out " + out);
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("cut.avi") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().filename().string().find("out") == std::string::npos);
  fs::remove_all(dir);
}
