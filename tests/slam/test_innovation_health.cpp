// The windowed NIS test (slam/ekf/innovation_health.hpp): on chi-square draws of the right dof it
// fails a window with probability alpha; an NIS too large for its covariance is flagged in the
// first window it fills, at the frame that closed it; frames without a fused measurement are
// not tested; the bound is the exact chi-square quantile.
#include <catch2/catch.hpp>
#include <cmath>

#include "slam/ekf/innovation_health.hpp"
#include "slam/util/chi_square.hpp"
#include "slam/util/rng.hpp"

using slam::InnovationHealthMonitor;
using slam::InnovationHealthOptions;

namespace {

double chiSquareDraw(slam::Rng& rng, int dof) {
  double s = 0.0;
  for (int k = 0; k < dof; ++k) {
    const double z = rng.normal();
    s += z * z;
  }
  return s;
}

}  // namespace

TEST_CASE("windowed NIS test: a consistent filter fails a window with probability alpha", "[unit][statistical][health]") {
  // Window 1: every frame is its own, independent test, so the count of failures is
  // binomial(20000, 0.01): mean 200, sd 14.1. Test size of the check: about 1e-4 (3.9 sd).
  InnovationHealthOptions o;
  o.window = 1;
  o.alpha = 0.01;
  InnovationHealthMonitor m(o);
  slam::Rng rng(20240613);
  for (int f = 0; f < 20000; ++f) m.addFrame(f, chiSquareDraw(rng, 4), 4);
  const slam::InnovationHealthReport& r = m.report();
  CHECK(r.windows_tested == 20000);
  CHECK(r.windows_failed > 145);
  CHECK(r.windows_failed < 255);
}

TEST_CASE("windowed NIS test: a filter whose NIS is 1.5 times too large is flagged in its first window",
          "[unit][health]") {
  InnovationHealthOptions o;  // the defaults: window 20, alpha 1e-6
  InnovationHealthMonitor m(o);
  slam::Rng rng(7);
  // Frames 0..9 consistent, then innovations sqrt(1.5) too large (NIS x 1.5) on 40 dof a frame.
  int flagged_at = -1;
  for (int f = 0; f < 200; ++f) {
    const double nis = chiSquareDraw(rng, 40) * (f >= 10 ? 1.5 : 1.0);
    m.addFrame(100 + f, nis, 40);
    if (m.report().inconsistent() && flagged_at < 0) flagged_at = 100 + f;
  }
  const slam::InnovationHealthReport& r = m.report();
  REQUIRE(r.inconsistent());
  CHECK(r.first_failed_frame == flagged_at);
  CHECK(r.first_failed_frame >= 110);
  CHECK(r.first_failed_frame <= 130);  // within one window of the change
  CHECK(r.windows_failed > 150);       // and it stays flagged
  CHECK(r.reason.find("frames ") != std::string::npos);
  CHECK(r.reason.find("-" + std::to_string(r.first_failed_frame) + ":") != std::string::npos);
  CHECK(r.reason.find("800 dof") != std::string::npos);
}

TEST_CASE("windowed gate test: a window where the gate rejected most measurements fails", "[unit][health]") {
  InnovationHealthOptions o;
  o.window = 4;
  InnovationHealthMonitor m(o);
  m.addFrame(0, 3.0, 4, 5, 3);  // 5 measured, 3 gated: fewer than min_measured (10) in the window
  CHECK(m.report().windows_tested == 1);
  CHECK_FALSE(m.report().inconsistent());
  m.addFrame(1, 2.0, 4, 5, 2);  // 10 measured, 5 gated: exactly half, not more
  CHECK_FALSE(m.report().inconsistent());
  m.addFrame(2, 0.0, 0, 2, 2);  // 12 measured, 7 gated
  REQUIRE(m.report().inconsistent());
  CHECK(m.report().first_failed_frame == 2);
  CHECK(m.report().reason.find("rejected 7 of 12") != std::string::npos);
  o.max_gated_fraction = 1.0;  // off
  InnovationHealthMonitor off(o);
  for (int f = 0; f < 10; ++f) off.addFrame(f, 0.0, 0, 10, 10);
  CHECK(off.report().windows_tested == 10);
  CHECK_FALSE(off.report().inconsistent());
}

TEST_CASE("windowed NIS test: the bound is the chi-square quantile of the window's dof, and frames without dof are not tested",
          "[unit][health]") {
  InnovationHealthOptions o;
  o.window = 3;
  o.alpha = 1e-3;
  const double b5 = slam::chiSquareQuantile(1.0 - 1e-3, 5);
  {
    InnovationHealthMonitor m(o);
    m.addFrame(0, 0.0, 0);  // nothing fused: not a test
    CHECK(m.report().windows_tested == 0);
    m.addFrame(1, 2.0, 2);
    m.addFrame(2, b5 - 2.0, 3);  // window {0, 1, 2}: exactly at the bound, 5 dof
    CHECK(m.report().windows_tested == 2);
    CHECK_FALSE(m.report().inconsistent());
    m.addFrame(3, 0.0, 0);  // window {1, 2, 3}: the same sum and dof
    CHECK_FALSE(m.report().inconsistent());
    m.addFrame(4, 0.0, 0);  // window {2, 3, 4}: 3 dof, sum b5 - 2 > its bound
    REQUIRE(m.report().inconsistent());
    CHECK(m.report().first_failed_frame == 4);
    CHECK(b5 - 2.0 > slam::chiSquareQuantile(1.0 - 1e-3, 3));
  }
  {
    InnovationHealthMonitor m(o);
    m.addFrame(0, 1.0, 2);
    m.addFrame(1, std::nan(""), 2);  // a non-finite NIS fails its window
    CHECK(m.report().first_failed_frame == 1);
  }
  {
    o.window = 0;  // off
    InnovationHealthMonitor m(o);
    m.addFrame(0, 1e12, 2);
    CHECK_FALSE(m.report().enabled);
    CHECK_FALSE(m.report().inconsistent());
    CHECK(m.report().windows_tested == 0);
  }
}
