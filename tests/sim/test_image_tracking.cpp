// sim/scoring/image_tracking: the front-end figures on hand-made records (counts, quantiles,
// per-axis sd, the temporal structure of the errors) and the CSV round trip.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "sim/scoring/image_tracking.hpp"

namespace {

sim::ImageMeasurementRecord meas(int frame, int id, Eigen::Vector2d err, bool detection = false, bool mismatch = false) {
  sim::ImageMeasurementRecord r;
  r.frame = frame;
  r.truth.id = id;
  r.truth.uv_true = Eigen::Vector2d(100, 200);
  r.truth.uv = r.truth.uv_true + err;
  r.truth.error_px = err.norm();
  r.truth.detection = detection;
  r.truth.known = true;
  r.truth.mismatch = mismatch;
  return r;
}

}  // namespace

TEST_CASE("image tracking figures of hand-made records", "[image][unit]") {
  std::vector<sim::ImageMeasurementRecord> m;
  // Track 1: a constant offset (0.3, -0.4) over 10 frames: lag-1 correlation 1, no spread.
  m.push_back(meas(0, 1, {0, 0}, true));
  for (int k = 1; k <= 10; ++k) m.push_back(meas(k, 1, {0.3, -0.4}));
  // Track 2: one mismatch (not in the matched figures).
  m.push_back(meas(3, 2, {0, 0}, true));
  m.push_back(meas(4, 2, {8.0, 0.0}, false, true));
  std::vector<sim::ImageTrackRecord> t(2);
  t[0].id = 1, t[0].truth.first_frame = 0, t[0].truth.last_frame = 10, t[0].truth.known = true;
  t[1].id = 2, t[1].truth.first_frame = 3, t[1].truth.last_frame = 4, t[1].truth.known = true, t[1].truth.mismatched = 1;
  sim::ImageTrackingStats st;
  st.add(m, t, 0.1);
  const nlohmann::json j = st.json(0.1);
  CHECK(j["measurements"]["detections"] == 2);
  CHECK(j["measurements"]["tracked"] == 11);
  CHECK(j["mismatch"]["count"] == 1);
  CHECK(j["mismatch"]["rate"].get<double>() == Approx(1.0 / 11));
  CHECK(j["error_px"]["matched"]["median"].get<double>() == Approx(0.5));
  CHECK(j["error_px"]["all_tracked"]["max"].get<double>() == Approx(8.0));
  CHECK(j["sigma_per_axis_px"]["rms"].get<double>() == Approx(std::sqrt(0.25 / 2)));
  CHECK(j["sigma_per_axis_px"]["within_track"].get<double>() == Approx(0.0).margin(1e-12));
  CHECK(j["sigma_per_axis_px"]["outside_claimed_3sigma"].get<double>() == Approx(1.0));  // 0.5 px > 3 x 0.1
  CHECK(j["error_lag1_autocorrelation"].get<double>() == Approx(1.0));
  CHECK(j["tracks"]["count"] == 2);
  CHECK(j["tracks"]["with_a_mismatch"] == 1);
  CHECK(j["tracks"]["length_frames"]["max"].get<double>() == 11.0);

  // Alternating errors: lag-1 correlation -1; their spread stays inside the track.
  std::vector<sim::ImageMeasurementRecord> alt;
  for (int k = 0; k < 20; ++k) alt.push_back(meas(k, 5, k % 2 ? Eigen::Vector2d(0.2, 0.2) : Eigen::Vector2d(-0.2, -0.2)));
  sim::ImageTrackingStats sa;
  sa.add(alt, {}, 1.0);
  const nlohmann::json ja = sa.json(1.0);
  CHECK(ja["error_lag1_autocorrelation"].get<double>() == Approx(-1.0));
  CHECK(ja["sigma_per_axis_px"]["within_track"].get<double>() == Approx(0.2));
}

TEST_CASE("image_measurements.csv and image_tracks.csv read back what was written", "[image][unit]") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "slambot_image_tracking_csv";
  std::filesystem::create_directories(dir);
  std::vector<sim::ImageMeasurementRecord> m = {meas(3, 1048580, {0.25, -0.125}), meas(4, 1048581, {1, 2}, true)};
  m[1].truth.known = false;
  m[1].truth.uv_true = Eigen::Vector2d(NAN, NAN);
  m[1].truth.error_px = NAN;
  std::vector<sim::ImageTrackRecord> t(1);
  t[0].id = 1048580;
  t[0].truth.known = true;
  t[0].truth.surface = 32769;
  t[0].truth.object = 1;
  t[0].truth.p = Eigen::Vector3d(0.1, -0.2, 1.25);
  t[0].truth.first_frame = 3, t[0].truth.last_frame = 9, t[0].truth.measured = 7, t[0].truth.mismatched = 2;
  std::ofstream((dir / "m.csv").string()) << sim::imageMeasurementsCsv(m);
  std::ofstream((dir / "t.csv").string()) << sim::imageTracksCsv(t);
  const auto m2 = sim::readImageMeasurementsCsv((dir / "m.csv").string());
  const auto t2 = sim::readImageTracksCsv((dir / "t.csv").string());
  REQUIRE(m2.size() == 2);
  CHECK(m2[0].frame == 3);
  CHECK(m2[0].truth.id == 1048580);
  CHECK((m2[0].truth.uv - m[0].truth.uv).norm() < 1e-6);
  CHECK(m2[0].truth.error_px == Approx(m[0].truth.error_px));
  CHECK(m2[1].truth.detection);
  CHECK_FALSE(m2[1].truth.known);
  CHECK(std::isnan(m2[1].truth.error_px));
  REQUIRE(t2.size() == 1);
  CHECK(t2[0].truth.surface == 32769);
  CHECK(t2[0].truth.object == 1);
  CHECK((t2[0].truth.p - t[0].truth.p).norm() < 1e-8);
  CHECK(t2[0].truth.mismatched == 2);
  std::ofstream((dir / "bad.csv").string()) << "frame,id\n1,2\n";
  CHECK_THROWS_WITH(sim::readImageMeasurementsCsv((dir / "bad.csv").string()),
                    Catch::Matchers::Contains("bad.csv:2") && Catch::Matchers::Contains("expected 11 columns"));
  std::filesystem::remove_all(dir);
}
