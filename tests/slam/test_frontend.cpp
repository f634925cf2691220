// The image front end: sub-pixel NCC on a synthetic blob, the search gate, the free-region
// grid, and tracking on images rendered from room_static (errors against the true projection
// of each detection's 3D point, mismatches by the id and depth buffers).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <vector>

#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "slam/frontend/feature_frontend.hpp"

namespace {

// A dark background with bright Gaussian blobs (sigma_px) at the given centres.
slam::GrayImage blobs(int w, int h, const std::vector<Eigen::Vector2d>& centres, double sigma_px = 2.0) {
  slam::GrayImage img;
  img.width = w;
  img.height = h;
  img.pixels.resize(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      double s = 30.0;
      for (const Eigen::Vector2d& c : centres)
        s += 200.0 * std::exp(-0.5 * ((u - c.x()) * (u - c.x()) + (v - c.y()) * (v - c.y())) / (sigma_px * sigma_px));
      img.pixels[static_cast<std::size_t>(v) * w + u] = static_cast<std::uint8_t>(std::lround(std::min(255.0, s)));
    }
  return img;
}

std::vector<std::uint8_t> patchAt(const slam::GrayImage& img, int u, int v, int side) {
  std::vector<std::uint8_t> p;
  for (int r = -side / 2; r <= side / 2; ++r)
    for (int c = -side / 2; c <= side / 2; ++c) p.push_back(img.at(u + c, v + r));
  return p;
}

slam::GrayImage grey(const render::RenderedImage& r) {
  cv::Mat rgb(r.height, r.width, CV_8UC3, const_cast<std::uint8_t*>(r.rgb.data()));
  cv::Mat g;
  cv::cvtColor(rgb, g, cv::COLOR_RGB2GRAY);
  slam::GrayImage img;
  img.width = r.width;
  img.height = r.height;
  img.pixels.assign(g.data, g.data + g.total());
  return img;
}

}  // namespace

TEST_CASE("quadraticPeakOffset recovers the peak of a sampled quadratic", "[frontend][unit]") {
  const Eigen::Vector2d peak(0.3, -0.4);
  double s[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2d d = Eigen::Vector2d(c - 1, r - 1) - peak;
      s[r][c] = 1.0 - (0.5 * d.x() * d.x() + 0.2 * d.x() * d.y() + 0.3 * d.y() * d.y());
    }
  const Eigen::Vector2d off = slam::quadraticPeakOffset(s);
  CHECK(off.x() == Approx(peak.x()).margin(1e-12));
  CHECK(off.y() == Approx(peak.y()).margin(1e-12));
}

TEST_CASE("NCC search with sub-pixel refinement recovers a known sub-pixel shift", "[frontend][unit]") {
  const slam::GrayImage ref = blobs(64, 64, {{32.0, 32.0}}, 2.5);
  const std::vector<std::uint8_t> templ = patchAt(ref, 32, 32, 11);
  for (const Eigen::Vector2d& shift : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(0.5, 0.45), Eigen::Vector2d(-0.35, 0.1),
                                       Eigen::Vector2d(2.25, -1.7), Eigen::Vector2d(0.0, 0.0)}) {
    const slam::GrayImage img = blobs(64, 64, {Eigen::Vector2d(32.0, 32.0) + shift}, 2.5);
    const slam::NccMatch m = slam::searchNcc(img, templ, 11, {32.0, 32.0}, Eigen::Matrix2d::Identity() * 4.0, 3.0, 40.0, 0.8);
    REQUIRE(m.found);
    const Eigen::Vector2d err = m.uv - (Eigen::Vector2d(32.0, 32.0) + shift);
    INFO("shift " << shift.transpose() << " found " << m.uv.transpose() << " NCC " << m.score);
    CHECK(err.norm() < 0.1);
  }
}

TEST_CASE("NCC search scores only the pixels inside the n-sigma ellipse", "[frontend][unit]") {
  // A thin ellipse along the image diagonal (3 sigma: 30 px along, 3 px across). The exact
  // template sits across the diagonal, inside the ellipse's bounding box but outside the
  // ellipse; a sub-pixel-shifted copy (a lower NCC) sits along it. The search must take the copy.
  const Eigen::Vector2d c(48.0, 48.0);
  const slam::GrayImage ref = blobs(96, 96, {c});
  const std::vector<std::uint8_t> templ = patchAt(ref, 48, 48, 11);
  const Eigen::Vector2d inside = c + Eigen::Vector2d(8.3, 8.3), outside = c + Eigen::Vector2d(10.0, -10.0);
  const slam::GrayImage img = blobs(96, 96, {inside, outside});
  Eigen::Matrix2d R;
  R << std::sqrt(0.5), -std::sqrt(0.5), std::sqrt(0.5), std::sqrt(0.5);
  const Eigen::Matrix2d S = R * Eigen::Vector2d(100.0, 1.0).asDiagonal() * R.transpose();
  const slam::NccMatch m = slam::searchNcc(img, templ, 11, c, S, 3.0, 40.0, 0.5);
  REQUIRE(m.found);
  INFO("found " << m.uv.transpose() << " NCC " << m.score << ", " << m.candidates << " candidates");
  CHECK((m.uv - inside).norm() < 0.2);
  const Eigen::Vector2d d = m.uv_int.cast<double>() - c;
  CHECK(d.dot(S.llt().solve(d)) <= 9.0);
  // The number of candidates is the number of integer pixels inside the ellipse.
  int inside_count = 0;
  for (int v = 0; v < 96; ++v)
    for (int u = 0; u < 96; ++u) {
      const Eigen::Vector2d e = Eigen::Vector2d(u, v) - c;
      inside_count += e.dot(S.llt().solve(e)) <= 9.0;
    }
  CHECK(m.candidates == inside_count);
  // Without the gate (a wide circle) the exact copy wins.
  const slam::NccMatch wide = slam::searchNcc(img, templ, 11, c, Eigen::Matrix2d::Identity() * 100.0, 3.0, 40.0, 0.5);
  REQUIRE(wide.found);
  CHECK((wide.uv - outside).norm() < 0.1);
}

TEST_CASE("Detection takes only grid cells with no live track", "[frontend][unit]") {
  // A checkerboard of 16 px squares: corners in every cell.
  slam::GrayImage img;
  img.width = 640;
  img.height = 480;
  img.pixels.resize(640 * 480);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) img.pixels[v * 640 + u] = ((u / 16 + v / 16) % 2) ? 220 : 40;
  slam::FrontEndOptions o;
  o.detect_in_track = false;
  o.max_features = 1000;
  slam::FrontEnd fe(o);
  const std::vector<slam::FeatureMeasurement> first = fe.detectNew(img, 0);
  const int cells = o.grid_cols * o.grid_rows;
  CHECK(static_cast<int>(first.size()) == cells);  // one per cell (max_new_per_cell = 1)
  std::set<int> used;
  for (const slam::FeatureMeasurement& f : first) used.insert(fe.cellOf(f.uv, 640, 480));
  CHECK(static_cast<int>(used.size()) == cells);
  // Nothing is free: no new feature.
  CHECK(fe.detectNew(img, 1).empty());
  // Free five cells: exactly those get a feature again.
  std::set<int> freed;
  for (int k = 0; k < 5; ++k) {
    const slam::FeatureMeasurement& f = first[static_cast<std::size_t>(7 * k + 3)];
    freed.insert(fe.cellOf(f.uv, 640, 480));
    fe.drop(f.id);
  }
  const std::vector<slam::FeatureMeasurement> again = fe.detectNew(img, 2);
  CHECK(again.size() == 5);
  std::set<int> got;
  for (const slam::FeatureMeasurement& f : again) {
    got.insert(fe.cellOf(f.uv, 640, 480));
    CHECK(f.id >= cells);  // fresh ids
  }
  CHECK(got == freed);
}

TEST_CASE("Warping the template by the predicted view change raises the NCC of a rotated view", "[frontend][unit]") {
  // A blurred corner and a blob beside it; the second view is the first rotated by 25 deg
  // (and scaled by 1.1) about the detected feature, so the feature stays where it was.
  cv::Mat ref(64, 64, CV_8UC1, cv::Scalar(30));
  ref(cv::Rect(32, 32, 32, 32)).setTo(210);
  cv::circle(ref, cv::Point(38, 26), 3, cv::Scalar(150), -1);
  cv::GaussianBlur(ref, ref, cv::Size(0, 0), 1.0);
  slam::GrayImage a;
  a.width = a.height = 64;
  a.pixels.assign(ref.data, ref.data + ref.total());
  slam::FrontEndOptions o;
  o.detect_in_track = false;
  o.ncc_threshold = 0.0;
  o.grid_cols = o.grid_rows = 1;
  double score[2] = {0.0, 0.0}, err[2] = {0.0, 0.0};
  for (int warp = 0; warp < 2; ++warp) {
    o.warp_template = warp == 1;
    slam::FrontEnd fe(o);
    const std::vector<slam::FeatureMeasurement> det = fe.detectNew(a, 0, 1);
    REQUIRE(det.size() == 1);
    const Eigen::Vector2d uv = det[0].uv;
    const cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y())), 25.0, 1.1);
    cv::Mat rot;
    cv::warpAffine(ref, rot, M, ref.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    slam::GrayImage b = a;
    b.pixels.assign(rot.data, rot.data + rot.total());
    slam::SearchRegion r;
    r.id = det[0].id;
    r.centre = uv;
    r.S = Eigen::Matrix2d::Identity() * 4.0;
    r.A << M.at<double>(0, 0), M.at<double>(0, 1), M.at<double>(1, 0), M.at<double>(1, 1);
    const slam::Frame f = fe.track(b, 1, 1.0 / 30, {r});
    REQUIRE(f.features.size() == 1);
    score[warp] = fe.tracks()[0].score;
    err[warp] = (f.features[0].uv - uv).norm();
  }
  INFO("NCC without warp " << score[0] << " (error " << err[0] << " px), with warp " << score[1] << " (error " << err[1]
                           << " px)");
  CHECK(score[1] > 0.95);
  CHECK(score[1] > score[0] + 0.05);
  CHECK(err[1] < 0.3);
}

namespace {

struct TrackingFigures {
  int detected = 0;          // features detected over the run
  int no_truth = 0;          // detections where the buffers show nothing
  int measured = 0;          // tracked measurements scored (frames after the detection)
  int mismatched = 0;        // ... whose pixel shows another surface or a point > 5 cm away
  double median_px = 0.0, p95_px = 0.0;
};

struct RoomFrames {
  slam::Pinhole cam;
  std::vector<slam::SE3> T_wc;
  std::vector<render::RenderedImage> images;
  std::vector<slam::GrayImage> grey;
};

// Frames 0..19 (30 frames/s) of room_static, rendered with the scenario's textures.
const RoomFrames& roomFrames() {
  static const RoomFrames rf = [] {
    RoomFrames out;
    sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml");
    if (!lr.ok()) throw std::runtime_error("room_static.yaml");
    const sim::Scenario& s = *lr.scenario;
    sim::Simulation run(s, 0);
    render::GlRendererOptions o;
    o.texture_seed = s.seed;
    render::GlRenderer r(s.camera.intrinsics, run.world().staticSolids(), o);
    out.cam = s.camera.intrinsics;
    for (int k = 0; k < 20; ++k) {
      const sim::SimFrame& f = run.step();
      const render::Scene sc = run.world().scene(s.camera.intrinsics, f.camera.T_wc);
      out.T_wc.push_back(f.camera.T_wc);
      out.images.push_back(r.render(sc));
      out.grey.push_back(grey(out.images.back()));
    }
    return out;
  }();
  return rf;
}

TrackingFigures trackRoom(slam::SearchMethod method, bool predict, slam::Detector detector = slam::Detector::kShiTomasi) {
  const RoomFrames& rf = roomFrames();
  slam::FrontEndOptions o;
  o.method = method;
  o.detector = detector;
  slam::FrontEnd fe(o);
  struct Truth {
    Eigen::Vector3d p_w;
    int surface;
  };
  std::map<int, Truth> truth;
  TrackingFigures fig;
  std::vector<double> err;
  for (std::size_t k = 0; k < rf.images.size(); ++k) {
    std::vector<slam::SearchRegion> pred;
    if (predict)
      for (const slam::FeatureTrack& t : fe.tracks()) {
        const auto it = truth.find(t.id);
        if (it == truth.end()) continue;
        slam::SearchRegion r;
        r.id = t.id;
        r.centre = slam::projectWorld(rf.cam, rf.T_wc[k], it->second.p_w);
        r.S = Eigen::Matrix2d::Identity() * 4.0;  // a filter's innovation: sigma 2 px
        pred.push_back(r);
      }
    const slam::Frame f = fe.track(rf.grey[k], static_cast<int>(k), k / 30.0, pred);
    for (const slam::FeatureMeasurement& m : f.features) {
      Eigen::Vector3d p_w;
      int surface = -1;
      const bool ok = render::pixelTruth(rf.images[k], rf.cam, rf.T_wc[k], m.uv, &p_w, &surface);
      const auto it = truth.find(m.id);
      if (it == truth.end()) {  // a new feature
        ++fig.detected;
        if (ok)
          truth[m.id] = {p_w, surface};
        else
          ++fig.no_truth;
        continue;
      }
      ++fig.measured;
      err.push_back((m.uv - slam::projectWorld(rf.cam, rf.T_wc[k], it->second.p_w)).norm());
      fig.mismatched += !ok || surface != it->second.surface || (p_w - it->second.p_w).norm() > 0.05;
    }
  }
  std::sort(err.begin(), err.end());
  if (!err.empty()) {
    fig.median_px = err[err.size() / 2];
    fig.p95_px = err[std::min(err.size() - 1, static_cast<std::size_t>(0.95 * err.size()))];
  }
  return fig;
}

}  // namespace

// Frames 0..19 of room_static, up to 100 features (8 x 6 grid, one new per free cell). Each
// detection's 3D point comes from the depth and id buffers (pixelTruth); the error of a
// tracked measurement is its distance to that point's true projection, a mismatch a tracked
// pixel showing another surface or a point more than 5 cm away. Measured (default options):
//   active search, true prediction, S = (2 px)^2 I: 73 detected, 1117 tracked, median 0.099 px,
//     95th 0.67 px, mismatch rate 0;
//   active search, default 10 px window: 72 / 1118, median 0.10 px, 95th 0.70 px, 0.63 %;
//   KLT: 73 / 1116, median 0.125 px, 95th 0.62 px, 0.18 %.
TEST_CASE("Front end on rendered room_static frames: tracking error and mismatches", "[frontend][scenario]") {
  struct Case {
    const char* name;
    slam::SearchMethod method;
    bool predict;
    slam::Detector detector;
  };
  using D = slam::Detector;
  for (const Case& c : {Case{"active, predicted 3 sigma ellipse", slam::SearchMethod::kActive, true, D::kShiTomasi},
                        Case{"active, default window", slam::SearchMethod::kActive, false, D::kShiTomasi},
                        Case{"KLT", slam::SearchMethod::kKlt, false, D::kShiTomasi},
                        Case{"FAST, active, predicted", slam::SearchMethod::kActive, true, D::kFast},
                        Case{"ORB, active, predicted", slam::SearchMethod::kActive, true, D::kOrb},
                        Case{"FAST, KLT", slam::SearchMethod::kKlt, false, D::kFast},
                        Case{"ORB, KLT", slam::SearchMethod::kKlt, false, D::kOrb}}) {
    const TrackingFigures fig = trackRoom(c.method, c.predict, c.detector);
    const double rate = fig.measured ? static_cast<double>(fig.mismatched) / fig.measured : 1.0;
    INFO(c.name << ": " << fig.detected << " detected (" << fig.no_truth << " without truth), " << fig.measured
                << " tracked measurements, median " << fig.median_px << " px, 95th " << fig.p95_px
                << " px, mismatch rate " << rate);
    CHECK(fig.detected >= 60);
    CHECK(fig.no_truth == 0);
    CHECK(fig.measured > 800);
    CHECK(fig.median_px < 0.25);
    CHECK(fig.p95_px < 1.5);
    CHECK(rate < 0.03);
  }
}
