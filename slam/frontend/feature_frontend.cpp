#include "slam/frontend/feature_frontend.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace slam {

namespace {

cv::Mat wrap(const GrayImage& img) {
  assert(img.pixels.size() == static_cast<std::size_t>(img.width) * img.height);
  return cv::Mat(img.height, img.width, CV_8UC1, const_cast<std::uint8_t*>(img.pixels.data()));
}

std::vector<std::uint8_t> toBytes(const cv::Mat& m) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m.rows) * m.cols);
  for (int r = 0; r < m.rows; ++r) std::copy(m.ptr<std::uint8_t>(r), m.ptr<std::uint8_t>(r) + m.cols, &out[r * m.cols]);
  return out;
}

bool nearIdentity(const Eigen::Matrix2d& A) { return (A - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-3; }

}  // namespace

Eigen::Vector2d quadraticPeakOffset(const double s[3][3]) {
  const Eigen::Vector2d g(0.5 * (s[1][2] - s[1][0]), 0.5 * (s[2][1] - s[0][1]));
  Eigen::Matrix2d H;
  H(0, 0) = s[1][0] - 2.0 * s[1][1] + s[1][2];
  H(1, 1) = s[0][1] - 2.0 * s[1][1] + s[2][1];
  H(0, 1) = H(1, 0) = 0.25 * (s[2][2] - s[2][0] - s[0][2] + s[0][0]);
  Eigen::Vector2d d;
  const double det = H(0, 0) * H(1, 1) - H(0, 1) * H(0, 1);
  if (H(0, 0) < 0.0 && det > 0.0) {
    // -H^-1 g for the 2 x 2 negative definite H (closed form, no inverse of a covariance).
    d = Eigen::Vector2d(-(H(1, 1) * g.x() - H(0, 1) * g.y()), -(H(0, 0) * g.y() - H(0, 1) * g.x())) / det;
  } else {
    d.x() = H(0, 0) < 0.0 ? -g.x() / H(0, 0) : 0.0;
    d.y() = H(1, 1) < 0.0 ? -g.y() / H(1, 1) : 0.0;
  }
  return d.cwiseMax(-1.0).cwiseMin(1.0);
}

NccMatch searchNcc(const GrayImage& img, const std::vector<std::uint8_t>& patch, int patch_side,
                   const Eigen::Vector2d& centre, const Eigen::Matrix2d& S, double gate_sigma,
                   double max_radius_px, double ncc_threshold) {
  assert(patch_side % 2 == 1 && patch.size() == static_cast<std::size_t>(patch_side) * patch_side);
  NccMatch m;
  const int h = patch_side / 2;
  const Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success) return m;
  // Bounding box of the ellipse: half-sides gate sqrt(S_ii).
  const double hx = std::min(max_radius_px, gate_sigma * std::sqrt(S(0, 0)));
  const double hy = std::min(max_radius_px, gate_sigma * std::sqrt(S(1, 1)));
  const int u_lo = std::max(h, static_cast<int>(std::ceil(centre.x() - hx)));
  const int u_hi = std::min(img.width - 1 - h, static_cast<int>(std::floor(centre.x() + hx)));
  const int v_lo = std::max(h, static_cast<int>(std::ceil(centre.y() - hy)));
  const int v_hi = std::min(img.height - 1 - h, static_cast<int>(std::floor(centre.y() + hy)));
  if (u_lo > u_hi || v_lo > v_hi) return m;
  // Scores one pixel beyond the box where the image allows, for the sub-pixel fit.
  const int ue_lo = std::max(h, u_lo - 1), ue_hi = std::min(img.width - 1 - h, u_hi + 1);
  const int ve_lo = std::max(h, v_lo - 1), ve_hi = std::min(img.height - 1 - h, v_hi + 1);
  const cv::Mat roi = wrap(img)(cv::Rect(ue_lo - h, ve_lo - h, ue_hi - ue_lo + patch_side, ve_hi - ve_lo + patch_side));
  const cv::Mat templ(patch_side, patch_side, CV_8UC1, const_cast<std::uint8_t*>(patch.data()));
  cv::Mat ncc;  // ncc(r, c) is the score at pixel (ue_lo + c, ve_lo + r)
  cv::matchTemplate(roi, templ, ncc, cv::TM_CCOEFF_NORMED);
  const Eigen::Matrix2d L = llt.matrixL();
  const double gate2 = gate_sigma * gate_sigma;
  int best_u = 0, best_v = 0;
  for (int v = v_lo; v <= v_hi; ++v)
    for (int u = u_lo; u <= u_hi; ++u) {
      const Eigen::Vector2d d(u - centre.x(), v - centre.y());
      if (L.triangularView<Eigen::Lower>().solve(d).squaredNorm() > gate2) continue;  // d^T S^-1 d
      ++m.candidates;
      const double s = ncc.at<float>(v - ve_lo, u - ue_lo);
      if (s > m.score) m.score = s, best_u = u, best_v = v;
    }
  if (m.candidates == 0 || m.score < ncc_threshold) return m;
  m.found = true;
  m.uv_int = Eigen::Vector2i(best_u, best_v);
  double s3[3][3];
  bool full = true;
  for (int r = -1; r <= 1; ++r)
    for (int c = -1; c <= 1; ++c) {
      const int u = best_u + c, v = best_v + r;
      if (u < ue_lo || u > ue_hi || v < ve_lo || v > ve_hi) {
        full = false;
        continue;
      }
      s3[r + 1][c + 1] = ncc.at<float>(v - ve_lo, u - ue_lo);
    }
  m.uv = m.uv_int.cast<double>();
  if (full) m.uv += quadraticPeakOffset(s3);
  return m;
}

struct FrontEnd::Impl {
  std::vector<FeatureTrack> tracks;
  std::map<int, std::vector<std::uint8_t>> patches;  // id -> patch_size^2 template
  std::map<int, cv::Mat> contexts;                    // id -> (2 patch_size - 1)^2 surroundings, for warps
  cv::Mat prev;                                       // last image (KLT reference)
  int next_id = 0;
};

FrontEnd::FrontEnd(const FrontEndOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  assert(options_.patch_size % 2 == 1 && options_.patch_size >= 3);
  assert(options_.grid_cols > 0 && options_.grid_rows > 0);
}
FrontEnd::~FrontEnd() = default;
FrontEnd::FrontEnd(FrontEnd&&) noexcept = default;
FrontEnd& FrontEnd::operator=(FrontEnd&&) noexcept = default;

const std::vector<FeatureTrack>& FrontEnd::tracks() const { return impl_->tracks; }

const std::vector<std::uint8_t>* FrontEnd::patch(int id) const {
  const auto it = impl_->patches.find(id);
  return it == impl_->patches.end() ? nullptr : &it->second;
}

void FrontEnd::drop(int id) {
  auto& t = impl_->tracks;
  t.erase(std::remove_if(t.begin(), t.end(), [id](const FeatureTrack& f) { return f.id == id; }), t.end());
  impl_->patches.erase(id);
  impl_->contexts.erase(id);
}

int FrontEnd::cellOf(const Eigen::Vector2d& uv, int width, int height) const {
  const int c = std::clamp(static_cast<int>(std::floor((uv.x() + 0.5) * options_.grid_cols / width)), 0, options_.grid_cols - 1);
  const int r = std::clamp(static_cast<int>(std::floor((uv.y() + 0.5) * options_.grid_rows / height)), 0, options_.grid_rows - 1);
  return r * options_.grid_cols + c;
}

Frame FrontEnd::track(const GrayImage& img, int frame_index, double t, const std::vector<SearchRegion>& predictions) {
  Frame frame;
  frame.index = frame_index;
  frame.t = t;
  const cv::Mat cur = wrap(img);
  const int h = options_.patch_size / 2;
  std::map<int, const SearchRegion*> pred;
  for (const SearchRegion& p : predictions) pred[p.id] = &p;
  std::vector<FeatureTrack> kept;
  kept.reserve(impl_->tracks.size());

  if (options_.method == SearchMethod::kActive) {
    const double r0 = options_.default_search_radius_px / options_.gate_sigma;
    std::vector<std::uint8_t> warped;
    for (FeatureTrack& f : impl_->tracks) {
      const auto it = pred.find(f.id);
      Eigen::Vector2d centre = f.uv;
      Eigen::Matrix2d S = Eigen::Matrix2d::Identity() * r0 * r0;
      const std::vector<std::uint8_t>* templ = &impl_->patches.at(f.id);
      if (it != pred.end()) {
        centre = it->second->centre;
        S = it->second->S;
        if (options_.warp_template && !nearIdentity(it->second->A)) {
          // Template pixel d (from its centre) shows the first image at A^-1 d.
          const Eigen::Matrix2d& A = it->second->A;  // a 2 x 2 warp (not a covariance): adjugate / det
          Eigen::Matrix2d Ai;
          Ai << A(1, 1), -A(0, 1), -A(1, 0), A(0, 0);
          Ai /= A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
          const cv::Mat& ctx = impl_->contexts.at(f.id);
          const double cc = 0.5 * (ctx.cols - 1);
          const Eigen::Vector2d off = Eigen::Vector2d::Constant(cc) - Ai * Eigen::Vector2d::Constant(h);
          const cv::Mat M = (cv::Mat_<double>(2, 3) << Ai(0, 0), Ai(0, 1), off.x(), Ai(1, 0), Ai(1, 1), off.y());
          cv::Mat w;
          cv::warpAffine(ctx, w, M, cv::Size(options_.patch_size, options_.patch_size),
                         cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
          warped = toBytes(w);
          templ = &warped;
        }
      }
      const NccMatch m = searchNcc(img, *templ, options_.patch_size, centre, S, options_.gate_sigma,
                                   options_.max_search_radius_px, options_.ncc_threshold);
      if (!m.found) continue;
      f.uv = m.uv;
      f.last_frame = frame_index;
      f.score = m.score;
      kept.push_back(f);
    }
  } else if (!impl_->tracks.empty() && !impl_->prev.empty()) {
    std::vector<cv::Point2f> p0, p1, back;
    for (const FeatureTrack& f : impl_->tracks) {
      p0.emplace_back(static_cast<float>(f.uv.x()), static_cast<float>(f.uv.y()));
      const auto it = pred.find(f.id);
      const Eigen::Vector2d g = it != pred.end() ? it->second->centre : f.uv;
      p1.emplace_back(static_cast<float>(g.x()), static_cast<float>(g.y()));
    }
    std::vector<std::uint8_t> status, status_back;
    std::vector<float> err, err_back;
    const cv::Size win(options_.klt_window_px, options_.klt_window_px);
    const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
    cv::calcOpticalFlowPyrLK(impl_->prev, cur, p0, p1, status, err, win, options_.klt_levels, crit,
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    const bool fb = options_.klt_fb_max_px > 0.0;
    if (fb) {
      back = p0;
      cv::calcOpticalFlowPyrLK(cur, impl_->prev, p1, back, status_back, err_back, win, options_.klt_levels, crit,
                               cv::OPTFLOW_USE_INITIAL_FLOW);
    }
    for (std::size_t i = 0; i < p0.size(); ++i) {
      if (!status[i]) continue;
      if (fb && (!status_back[i] || std::hypot(back[i].x - p0[i].x, back[i].y - p0[i].y) > options_.klt_fb_max_px))
        continue;
      const Eigen::Vector2d uv(p1[i].x, p1[i].y);
      if (uv.x() < h || uv.y() < h || uv.x() > img.width - 1 - h || uv.y() > img.height - 1 - h) continue;
      FeatureTrack f = impl_->tracks[i];
      f.uv = uv;
      f.last_frame = frame_index;
      f.score = 1.0 - err[i] / 255.0;
      kept.push_back(f);
    }
  }

  for (const FeatureTrack& f : impl_->tracks)
    if (std::none_of(kept.begin(), kept.end(), [&](const FeatureTrack& k) { return k.id == f.id; })) {
      impl_->patches.erase(f.id);
      impl_->contexts.erase(f.id);
    }
  impl_->tracks = std::move(kept);
  for (const FeatureTrack& f : impl_->tracks) frame.features.push_back({f.id, f.uv, options_.pixel_sigma_px});
  if (options_.detect_in_track) {
    const std::vector<FeatureMeasurement> fresh = detectNew(img, frame_index);
    frame.features.insert(frame.features.end(), fresh.begin(), fresh.end());
  }
  cur.copyTo(impl_->prev);
  return frame;
}

std::vector<FeatureMeasurement> FrontEnd::detectNew(const GrayImage& img, int frame_index, int max_new) {
  std::vector<FeatureMeasurement> out;
  const cv::Mat cur = wrap(img);
  const int cells = options_.grid_cols * options_.grid_rows;
  std::vector<int> in_cell(cells, 0);
  std::vector<bool> occupied(cells, false);
  for (const FeatureTrack& f : impl_->tracks) occupied[cellOf(f.uv, img.width, img.height)] = true;
  int room = options_.max_features - static_cast<int>(impl_->tracks.size());
  if (max_new >= 0) room = std::min(room, max_new);
  if (room <= 0) return out;

  cv::Mat mask(img.height, img.width, CV_8UC1, cv::Scalar(0));
  int free_cells = 0;
  const int b = std::max(options_.border_px, options_.patch_size / 2 + 1);
  for (int r = 0; r < options_.grid_rows; ++r)
    for (int c = 0; c < options_.grid_cols; ++c) {
      if (occupied[r * options_.grid_cols + c]) continue;
      ++free_cells;
      const int u0 = std::max(b, c * img.width / options_.grid_cols), u1 = std::min(img.width - b, (c + 1) * img.width / options_.grid_cols);
      const int v0 = std::max(b, r * img.height / options_.grid_rows), v1 = std::min(img.height - b, (r + 1) * img.height / options_.grid_rows);
      if (u1 > u0 && v1 > v0) mask(cv::Rect(u0, v0, u1 - u0, v1 - v0)).setTo(255);
    }
  if (free_cells == 0) return out;
  std::vector<cv::Point2f> corners;
  if (options_.detector == Detector::kShiTomasi) {
    // No cap on the count (0): a cap would fill the first rows of cells with tied corners.
    cv::goodFeaturesToTrack(cur, corners, 0, options_.quality_level,
                            options_.min_distance_px, mask, options_.block_size);
  } else {
    std::vector<cv::KeyPoint> kps;
    if (options_.detector == Detector::kFast) {
      cv::FAST(cur, kps, options_.fast_threshold, true);
    } else {
      // ORB's own cap (nfeatures) is generous: the grid and max_features below choose.
      const cv::Ptr<cv::ORB> orb = cv::ORB::create(2000, 1.2f, 8, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, options_.fast_threshold);
      orb->detect(cur, kps, mask);
    }
    // Strongest first; ties by position, so the order does not depend on the detector's.
    std::sort(kps.begin(), kps.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      if (a.response != b.response) return a.response > b.response;
      if (a.pt.y != b.pt.y) return a.pt.y < b.pt.y;
      return a.pt.x < b.pt.x;
    });
    for (const cv::KeyPoint& k : kps) {
      const int u = static_cast<int>(std::lround(k.pt.x)), v = static_cast<int>(std::lround(k.pt.y));
      if (u < 0 || v < 0 || u >= img.width || v >= img.height || mask.at<unsigned char>(v, u) == 0) continue;
      corners.push_back(k.pt);
    }
  }
  const int h = options_.patch_size / 2;
  const double d2 = options_.min_distance_px * options_.min_distance_px;
  const std::size_t n_old = impl_->tracks.size();
  for (const cv::Point2f& p : corners) {  // strongest first
    if (static_cast<int>(out.size()) >= room) break;
    const Eigen::Vector2d uv(std::round(p.x), std::round(p.y));
    const int cell = cellOf(uv, img.width, img.height);
    if (in_cell[cell] >= options_.max_new_per_cell) continue;
    bool close = false;
    // goodFeaturesToTrack spaces its corners itself; FAST's and ORB's are spaced here, from the
    // live tracks and from the new ones taken before.
    const std::size_t n_check = options_.detector == Detector::kShiTomasi ? n_old : impl_->tracks.size();
    for (std::size_t i = 0; i < n_check && !close; ++i) close = (impl_->tracks[i].uv - uv).squaredNorm() < d2;
    if (close) continue;
    ++in_cell[cell];
    FeatureTrack f;
    f.id = impl_->next_id++;
    f.uv = f.uv_first = uv;
    f.first_frame = f.last_frame = frame_index;
    f.score = 1.0;
    const int u = static_cast<int>(uv.x()), v = static_cast<int>(uv.y());
    impl_->patches[f.id] = toBytes(cur(cv::Rect(u - h, v - h, options_.patch_size, options_.patch_size)));
    cv::Mat ctx;
    const int cs = 2 * options_.patch_size - 1;
    cv::getRectSubPix(cur, cv::Size(cs, cs), cv::Point2f(static_cast<float>(u), static_cast<float>(v)), ctx);
    impl_->contexts[f.id] = ctx;
    impl_->tracks.push_back(f);
    out.push_back({f.id, uv, options_.pixel_sigma_px});
  }
  cur.copyTo(impl_->prev);  // the reference of the next KLT step
  return out;
}

}  // namespace slam
