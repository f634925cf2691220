// Overlays and videos: the gate ellipse against the gate_sigma contour of S (axis-aligned and
// rotated), marker colours and shapes by role, the caption at any image size, clipping of
// features outside the image, and Motion-JPEG videos read back by cv::VideoCapture.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "viz/overlay.hpp"
#include "viz/video_writer.hpp"

namespace fs = std::filesystem;

namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

Image uniform(int width, int height, std::uint8_t grey) {
  return {width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3, grey)};
}

viz::OverlayFrame frameOf(const Image& img) {
  viz::OverlayFrame f;
  f.width = img.width;
  f.height = img.height;
  f.rgb = img.rgb.data();
  return f;
}

std::array<std::uint8_t, 3> at(const std::vector<std::uint8_t>& rgb, int width, int u, int v) {
  const std::size_t i = 3 * (static_cast<std::size_t>(v) * width + u);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

std::string str(const std::array<std::uint8_t, 3>& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + ")";
}

// Some pixel within Chebyshev distance `reach` of the pixel nearest to p has colour c.
bool colourNear(const std::vector<std::uint8_t>& rgb, int width, int height, const Eigen::Vector2d& p, int reach,
                const std::array<std::uint8_t, 3>& c) {
  const int u0 = static_cast<int>(std::lround(p.x())), v0 = static_cast<int>(std::lround(p.y()));
  for (int v = v0 - reach; v <= v0 + reach; ++v)
    for (int u = u0 - reach; u <= u0 + reach; ++u)
      if (u >= 0 && v >= 0 && u < width && v < height && at(rgb, width, u, v) == c) return true;
  return false;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_viz_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST_CASE("the search ellipse is the gate_sigma contour of S, axis-aligned and rotated", "[viz][unit]") {
  struct Case {
    double sigma_major, sigma_minor;  // [px]
    double angle_deg;                 // of the major axis from +u towards +v (clockwise on screen)
    double gate;
  };
  // Non-integer angles: cv::ellipse would round them to whole degrees.
  const Case cases[] = {{12.0, 5.0, 0.0, 3.0}, {12.0, 5.0, 33.7, 3.0}, {10.0, 4.0, -61.2, 3.0}, {6.0, 5.5, 101.4, 2.0},
                        {25.0, 4.0, 12.6, 3.0}};
  const Image img = uniform(240, 200, 0);
  const Eigen::Vector2d c(120.3, 99.6);
  const std::array<std::uint8_t, 3> colour = viz::roleColour(viz::FeatureRole::Static);
  viz::OverlayOptions o;
  o.draw_ids = false;
  o.draw_caption = false;

  for (const Case& k : cases) {
    const double th = k.angle_deg * M_PI / 180.0;
    const Eigen::Vector2d v1(std::cos(th), std::sin(th)), v0(-std::sin(th), std::cos(th));
    const Eigen::Matrix2d S = k.sigma_major * k.sigma_major * v1 * v1.transpose() +
                              k.sigma_minor * k.sigma_minor * v0 * v0.transpose();
    INFO("sigma " << k.sigma_major << " x " << k.sigma_minor << " px, angle " << k.angle_deg << " deg, gate " << k.gate);

    viz::OverlayFrame f = frameOf(img);
    viz::OverlayFeature feat;
    feat.id = 3;
    feat.measured = true;
    feat.uv = c;  // the marker sits at the centre; no innovation line
    feat.role = viz::FeatureRole::Static;
    feat.has_region = true;
    feat.centre = c;
    feat.S = S;
    feat.gate_sigma = k.gate;
    f.features.push_back(feat);
    const std::vector<std::uint8_t> out = viz::drawOverlay(f, o);
    REQUIRE(out.size() == img.rgb.size());

    // Every drawn pixel away from the marker lies on the contour: its Mahalanobis distance is
    // the gate up to 1 px of distance, which changes it by at most 1 / sigma_minor.
    const Eigen::LLT<Eigen::Matrix2d> llt(S);
    int on_contour = 0;
    double worst = 0.0;
    for (int v = 0; v < img.height; ++v)
      for (int u = 0; u < img.width; ++u) {
        if (at(out, img.width, u, v) != colour) continue;
        const Eigen::Vector2d d = Eigen::Vector2d(u, v) - c;
        if (d.norm() <= o.marker_radius_px + 1.5) continue;
        const double m = std::sqrt(d.dot(llt.solve(d)));
        worst = std::max(worst, std::abs(m - k.gate));
        ++on_contour;
      }
    CHECK(worst <= 1.0 / k.sigma_minor);
    // An 8-connected outline has at least perimeter / sqrt(2) pixels (Ramanujan's perimeter).
    const double a = k.gate * k.sigma_major, b = k.gate * k.sigma_minor;
    const double perimeter = M_PI * (3.0 * (a + b) - std::sqrt((3.0 * a + b) * (a + 3.0 * b)));
    CHECK(on_contour >= 0.9 * perimeter / std::sqrt(2.0));

    // Through the four ends of the principal axes, and not through points 15 % inside or outside.
    for (double s : {-1.0, 1.0}) {
      CHECK(colourNear(out, img.width, img.height, c + s * a * v1, 1, colour));
      CHECK(colourNear(out, img.width, img.height, c + s * b * v0, 1, colour));
      for (double scale : {0.85, 1.15}) {
        CHECK_FALSE(colourNear(out, img.width, img.height, c + s * scale * a * v1, 0, colour));
        CHECK_FALSE(colourNear(out, img.width, img.height, c + s * scale * b * v0, 0, colour));
      }
    }
  }
}

TEST_CASE("markers take their role's colour: a cross where measured, a hollow circle at the prediction otherwise",
          "[viz][unit]") {
  const viz::FeatureRole roles[] = {viz::FeatureRole::Candidate, viz::FeatureRole::Static,      viz::FeatureRole::Moving,
                                    viz::FeatureRole::Undecided, viz::FeatureRole::KnownTarget, viz::FeatureRole::Lost};
  const Image img = uniform(200, 100, 0);
  viz::OverlayOptions o;
  o.draw_ids = false;
  o.draw_caption = false;
  const int r = o.marker_radius_px;
  viz::OverlayFrame f = frameOf(img);
  for (int i = 0; i < 6; ++i) {
    viz::OverlayFeature m;  // measured, at (20 + 30 i, 20)
    m.id = i;
    m.role = roles[i];
    m.measured = true;
    m.uv = Eigen::Vector2d(20 + 30 * i, 20);
    f.features.push_back(m);
    viz::OverlayFeature p = m;  // not measured, no region: hollow at uv, (20 + 30 i, 50)
    p.measured = false;
    p.uv = Eigen::Vector2d(20 + 30 * i, 50);
    f.features.push_back(p);
    viz::OverlayFeature q = p;  // not measured, with a region: hollow at the predicted centre, (20 + 30 i, 80)
    q.uv = Eigen::Vector2d(20 + 30 * i + 10, 70);
    q.has_region = true;
    q.centre = Eigen::Vector2d(20 + 30 * i, 80);
    q.S = Eigen::Matrix2d::Identity();  // a 2 px gate circle: between the centre and the marker's ring
    q.gate_sigma = 2.0;
    f.features.push_back(q);
  }
  const std::vector<std::uint8_t> out = viz::drawOverlay(f, o);
  const std::array<std::uint8_t, 3> black{0, 0, 0};
  for (int i = 0; i < 6; ++i) {
    const std::array<std::uint8_t, 3> c = viz::roleColour(roles[i]);
    INFO("role " << i << " colour " << str(c));
    for (int j = 0; j < i; ++j) CHECK(viz::roleColour(roles[j]) != c);
    const int u = 20 + 30 * i;
    // Cross: the centre and the four arm ends, not the diagonal.
    CHECK(at(out, img.width, u, 20) == c);
    CHECK(at(out, img.width, u + r, 20) == c);
    CHECK(at(out, img.width, u - r, 20) == c);
    CHECK(at(out, img.width, u, 20 + r) == c);
    CHECK(at(out, img.width, u, 20 - r) == c);
    CHECK(at(out, img.width, u + 2, 20 + 2) == black);
    // Hollow circle: the ring, not the centre.
    for (int v : {50, 80}) {
      CHECK(at(out, img.width, u, v) == black);
      CHECK(at(out, img.width, u + r, v) == c);
      CHECK(at(out, img.width, u, v - r) == c);
    }
    // The third feature's uv (a stale measurement) gets nothing.
    CHECK(at(out, img.width, u + 10, 70) == black);
  }
}

TEST_CASE("the caption counts features by role and is safe at any image size", "[viz][unit]") {
  viz::OverlayFrame f;
  f.frame = 7;
  f.t = 0.25;
  f.caption = "room_walkers";
  const viz::FeatureRole roles[] = {viz::FeatureRole::Static, viz::FeatureRole::Moving,    viz::FeatureRole::Candidate,
                                    viz::FeatureRole::Static, viz::FeatureRole::Candidate, viz::FeatureRole::KnownTarget,
                                    viz::FeatureRole::Candidate};
  for (viz::FeatureRole r : roles) {
    viz::OverlayFeature x;
    x.role = r;
    x.measured = true;
    x.uv = Eigen::Vector2d(5, 5);
    f.features.push_back(x);
  }
  CHECK(viz::captionText(f) ==
        "frame 7  t 0.250 s  static 2 moving 1 candidate 3 undecided 0 target 1 lost 0  room_walkers");

  f.caption = std::string(300, 'x');  // longer than any image is wide
  for (const auto& wh : {std::pair<int, int>{1, 1}, {3, 2}, {17, 9}, {640, 480}}) {
    const Image img = uniform(wh.first, wh.second, 128);
    viz::OverlayFrame g = f;
    g.width = img.width;
    g.height = img.height;
    g.rgb = img.rgb.data();
    INFO(img.width << " x " << img.height);
    const std::vector<std::uint8_t> out = viz::drawOverlay(g);
    REQUIRE(out.size() == img.rgb.size());
    if (img.width == 640) {
      // Drawn in the top-left band, nothing far below it.
      int changed_top = 0;
      for (int v = 0; v < 16; ++v)
        for (int u = 100; u < 600; ++u) changed_top += at(out, 640, u, v) != at(img.rgb, 640, u, v);
      CHECK(changed_top > 1000);
      for (int u = 0; u < 640; ++u) CHECK(at(out, 640, u, 300) == at(img.rgb, 640, u, 300));
    }
  }
}

TEST_CASE("features and ellipses outside the image are clipped, non-finite or absurd ones left out", "[viz][unit]") {
  const Image img = uniform(64, 48, 0);
  viz::OverlayFrame f = frameOf(img);
  viz::OverlayOptions o;
  o.draw_caption = false;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  auto feature = [](Eigen::Vector2d uv, bool measured, viz::FeatureRole role) {
    viz::OverlayFeature x;
    x.id = 12345;
    x.uv = uv;
    x.measured = measured;
    x.role = role;
    return x;
  };
  // Crossing the left border: the arm's right half shows.
  f.features.push_back(feature({-2.0, 20.0}, true, viz::FeatureRole::Static));
  // Far outside, at infinity, NaN, absurd values: nothing shows, nothing breaks.
  f.features.push_back(feature({70.0, 60.0}, true, viz::FeatureRole::Moving));
  f.features.push_back(feature({1e9, -1e9}, true, viz::FeatureRole::Moving));
  f.features.push_back(feature({nan, 5.0}, true, viz::FeatureRole::Moving));
  f.features.push_back(feature({inf, -inf}, false, viz::FeatureRole::Moving));
  // Not measured with a region: the marker goes to the predicted centre (30, 24), the ellipse
  // only where S is usable.
  viz::OverlayFeature e = feature({-1e12, 1e12}, false, viz::FeatureRole::Moving);
  e.id = -1;
  e.has_region = true;
  e.centre = Eigen::Vector2d(30, 24);
  e.S = Eigen::Matrix2d::Identity() * 1e14;  // gate 3e7 px: left out
  f.features.push_back(e);
  e.S = Eigen::Matrix2d::Identity() * nan;
  f.features.push_back(e);
  e.S = -Eigen::Matrix2d::Identity();  // not positive definite
  f.features.push_back(e);
  e.centre = Eigen::Vector2d(nan, 1.0);
  f.features.push_back(e);
  // An ellipse centred outside, reaching in: radius 20 about (-10, 24) passes through (10, 24).
  viz::OverlayFeature in = feature({-10.0, 24.0}, false, viz::FeatureRole::KnownTarget);
  in.has_region = true;
  in.centre = in.uv;
  in.S = Eigen::Matrix2d::Identity() * 400.0;
  in.gate_sigma = 1.0;
  f.features.push_back(in);

  const std::vector<std::uint8_t> out = viz::drawOverlay(f, o);
  REQUIRE(out.size() == img.rgb.size());
  const std::array<std::uint8_t, 3> black{0, 0, 0};
  CHECK(at(out, 64, 0, 20) == viz::roleColour(viz::FeatureRole::Static));
  CHECK(at(out, 64, 2, 20) == viz::roleColour(viz::FeatureRole::Static));
  CHECK(colourNear(out, 64, 48, {10.0, 24.0}, 1, viz::roleColour(viz::FeatureRole::KnownTarget)));
  // Red only in the ring of the hollow marker at (30, 24): the other moving features lie
  // outside or are left out, and so are the ellipses of the absurd S.
  int red_elsewhere = 0;
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u)
      red_elsewhere += at(out, 64, u, v) == viz::roleColour(viz::FeatureRole::Moving) &&
                       Eigen::Vector2d(u - 30.0, v - 24.0).norm() > o.marker_radius_px + 1.5;
  CHECK(red_elsewhere == 0);
  CHECK(at(out, 64, 30 + o.marker_radius_px, 24) == viz::roleColour(viz::FeatureRole::Moving));
  CHECK(at(out, 64, 30, 24) == black);
  CHECK(at(out, 64, 40, 40) == black);
}

TEST_CASE("video writer: frames read back by cv::VideoCapture with their count, size and content", "[viz][video][unit]") {
  const fs::path dir = scratch("video");
  const std::string path = (dir / "run.avi").string();
  const int W = 160, H = 120, N = 12;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int k = 0; k < N; ++k) {
    // Red rises left to right, green top to bottom, blue is constant (so swapped channels show),
    // and a white square moves 10 px per frame (so each frame differs from its neighbours).
    Image img = uniform(W, H, 0);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        std::uint8_t* p = &img.rgb[3 * (static_cast<std::size_t>(v) * W + u)];
        p[0] = static_cast<std::uint8_t>(u * 255 / (W - 1));
        p[1] = static_cast<std::uint8_t>(v * 255 / (H - 1));
        p[2] = 40;
        if (u >= 5 + 10 * k && u < 25 + 10 * k && v >= 50 && v < 70) p[0] = p[1] = p[2] = 255;
      }
    frames.push_back(std::move(img.rgb));
  }
  {
    viz::VideoWriter w(path, W, H, 30.0);
    CHECK(fs::is_regular_file(w.temporaryPath()));
    CHECK_FALSE(fs::exists(path));
    for (const auto& fr : frames) w.write(fr);
    CHECK(w.framesWritten() == N);
    w.close();
    CHECK_FALSE(fs::exists(w.temporaryPath()));
  }
  REQUIRE(fs::is_regular_file(path));

  cv::VideoCapture cap(path, cv::CAP_OPENCV_MJPEG);
  REQUIRE(cap.isOpened());
  CHECK(cap.get(cv::CAP_PROP_FRAME_COUNT) == N);
  int n = 0;
  cv::Mat bgr, rgb;
  while (cap.read(bgr)) {
    INFO("frame " << n);
    REQUIRE(n < N);
    CHECK(bgr.cols == W);
    CHECK(bgr.rows == H);
    REQUIRE(bgr.type() == CV_8UC3);
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    auto meanAbsDiff = [&](const std::vector<std::uint8_t>& ref) {
      const cv::Mat r(H, W, CV_8UC3, const_cast<std::uint8_t*>(ref.data()));
      cv::Mat d;
      cv::absdiff(rgb, r, d);
      const cv::Scalar m = cv::mean(d);
      return (m[0] + m[1] + m[2]) / 3.0;
    };
    const double own = meanAbsDiff(frames[n]);
    CHECK(own < 3.0);  // grey levels; JPEG at quality 90
    if (n + 1 < N) CHECK(meanAbsDiff(frames[n + 1]) > own + 2.0);  // in order, not repeated
    ++n;
  }
  CHECK(n == N);
  fs::remove_all(dir);
}

TEST_CASE("video writer: unwritable paths and bad names fail naming the path, and nothing remains without close()",
          "[viz][video][unit]") {
  const fs::path dir = scratch("video_errors");
  const std::vector<std::uint8_t> grey(32 * 24 * 3, 128);

  const std::string nowhere = (dir / "no_such_dir" / "out.avi").string();
  CHECK_THROWS_AS(viz::VideoWriter(nowhere, 32, 24, 30.0), std::runtime_error);
  CHECK_THROWS_WITH(viz::VideoWriter(nowhere, 32, 24, 30.0), Catch::Contains(nowhere));
  CHECK_FALSE(fs::exists(dir / "no_such_dir"));
  const std::string mp4 = (dir / "out.mp4").string();
  CHECK_THROWS_WITH(viz::VideoWriter(mp4, 32, 24, 30.0), Catch::Contains(mp4) && Catch::Contains(".avi"));
  CHECK_THROWS_AS(viz::VideoWriter((dir / "a.avi").string(), 0, 24, 30.0), std::invalid_argument);
  CHECK_THROWS_AS(viz::VideoWriter((dir / "a.avi").string(), 32, 24, 0.0), std::invalid_argument);

  // Abandoned: destroyed without close(), nothing remains.
  const std::string abandoned = (dir / "abandoned.avi").string();
  std::string tmp;
  {
    viz::VideoWriter w(abandoned, 32, 24, 30.0);
    tmp = w.temporaryPath();
    w.write(grey);
    w.write(grey);
    CHECK_THROWS_AS(w.write(std::vector<std::uint8_t>(10)), std::invalid_argument);
    CHECK(fs::is_regular_file(tmp));
  }
  CHECK_FALSE(fs::exists(abandoned));
  CHECK_FALSE(fs::exists(tmp));
  CHECK(fs::is_empty(dir));

  // Closed: replaces a file already at the path; close() twice is harmless; no writes after.
  const std::string replaced = (dir / "replaced.avi").string();
  std::ofstream(replaced) << "old";
  viz::VideoWriter w(replaced, 32, 24, 30.0);
  w.write(grey);
  w.close();
  w.close();
  CHECK_THROWS_AS(w.write(grey), std::logic_error);
  CHECK(fs::file_size(replaced) > 3);
  cv::VideoCapture cap(replaced, cv::CAP_OPENCV_MJPEG);
  CHECK(cap.isOpened());
  fs::remove_all(dir);
}
