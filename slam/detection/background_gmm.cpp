#include "slam/detection/background_gmm.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "slam/detection/motion_compensation.hpp"

namespace slam::detection {

BackgroundGmm::BackgroundGmm(const GmmOptions& options) : options_(options) {
  if (options_.max_modes < 1 || options_.max_modes > 255)
    throw std::invalid_argument("GmmOptions::max_modes: expected 1 to 255, found " + std::to_string(options_.max_modes));
  if (options_.history < 1)
    throw std::invalid_argument("GmmOptions::history: expected >= 1 frame, found " + std::to_string(options_.history));
  if (!(options_.var_threshold > 0.0f) || !(options_.var_threshold_gen > 0.0f) || !(options_.var_init > 0.0f))
    throw std::invalid_argument("GmmOptions: var_threshold, var_threshold_gen and var_init must be > 0");
}

void BackgroundGmm::reset(const ImageU8& image) {
  width_ = image.width;
  height_ = image.height;
  channels_ = image.channels;
  frames_ = 0;
  const std::size_t slots = image.pixels() * static_cast<std::size_t>(options_.max_modes);
  weight_.assign(slots, 0.0f);
  variance_.assign(slots, 0.0f);
  mean_.assign(slots * static_cast<std::size_t>(channels_), 0.0f);
  modes_used_.assign(image.pixels(), 0);
}

long BackgroundGmm::warp(const Eigen::Matrix3d& H_new_old) {
  if (frames_ == 0) return 0;
  return warp(homographyMap(width_, height_, H_new_old.inverse()));
}

long BackgroundGmm::warp(const std::vector<Eigen::Vector2d>& source) {
  if (frames_ == 0) return 0;
  assert(source.size() == static_cast<std::size_t>(width_) * height_);
  const int K = options_.max_modes, C = channels_;
  std::vector<float> weight(weight_.size(), 0.0f), variance(variance_.size(), 0.0f), mean(mean_.size(), 0.0f);
  std::vector<std::uint8_t> used(modes_used_.size(), 0);
  long uncovered = 0;
  for (std::size_t q = 0; q < source.size(); ++q) {
    const double u = source[q](0), v = source[q](1);
    if (!(u >= -0.5 && u < width_ - 0.5 && v >= -0.5 && v < height_ - 0.5)) {  // also NaN
      ++uncovered;
      continue;
    }
    const long us = std::lround(u), vs = std::lround(v);
    const std::size_t p = static_cast<std::size_t>(vs) * width_ + us;
    used[q] = modes_used_[p];
    std::copy_n(&weight_[p * K], K, &weight[q * K]);
    std::copy_n(&variance_[p * K], K, &variance[q * K]);
    std::copy_n(&mean_[p * K * C], K * C, &mean[q * K * C]);
  }
  weight_.swap(weight);
  variance_.swap(variance);
  mean_.swap(mean);
  modes_used_.swap(used);
  return uncovered;
}

LabelImage BackgroundGmm::apply(const ImageU8& image, BackgroundCosts* costs) {
  if (image.channels != 1 && image.channels != 3)
    throw std::invalid_argument("BackgroundGmm::apply: expected a grey or 3-channel image, found " +
                                std::to_string(image.channels) + " channels");
  assert(image.data.size() == image.pixels() * static_cast<std::size_t>(image.channels));
  if (frames_ == 0 || image.width != width_ || image.height != height_ || image.channels != channels_ ||
      options_.learning_rate >= 1.0)
    reset(image);
  ++frames_;
  // MOG2's schedule: 1/(2n) while that is above 1/history, a given rate after the first frame.
  const double rate = options_.learning_rate >= 0.0 && frames_ > 1
                          ? options_.learning_rate
                          : 1.0 / std::min(2 * frames_, options_.history);
  // Single precision throughout, as MOG2 computes, so that decisions at a threshold agree.
  const float alpha = static_cast<float>(rate);
  const float keep = 1.0f - alpha;
  const float prune = static_cast<float>(-rate * static_cast<double>(options_.complexity_reduction));
  const float Tb = options_.var_threshold, TB = options_.background_ratio, Tg = options_.var_threshold_gen;
  const float var_lo = std::min(options_.var_min, options_.var_max);
  const float var_hi = std::max(options_.var_min, options_.var_max);
  const int K = options_.max_modes;
  const float fg_cost = 0.5f * Tb;

  LabelImage mask(width_, height_);
  if (costs) {
    costs->width = width_;
    costs->height = height_;
    costs->foreground = fg_cost;
    costs->background.resize(image.pixels());
  }

  long shadows = 0;
  const std::size_t n_pixels = image.pixels();
  // The pixel loop is compiled for each channel count and with or without the costs, so that
  // the inner loops have fixed lengths (the arithmetic and its order are the same in all four).
  auto pixels = [&](auto channels, auto want_costs) {
  constexpr int C = decltype(channels)::value;
  constexpr bool kCosts = decltype(want_costs)::value;
  for (std::size_t p = 0; p < n_pixels; ++p) {
    float x[3];
    for (int c = 0; c < C; ++c) x[c] = static_cast<float>(image.data[p * C + c]);
    float* W = &weight_[p * K];
    float* V = &variance_[p * K];
    float* M = &mean_[p * K * C];
    auto swapSlots = [&](int a, int b) {
      std::swap(W[a], W[b]);
      std::swap(V[a], V[b]);
      for (int c = 0; c < C; ++c) std::swap(M[a * C + c], M[b * C + c]);
    };

    bool background = false, fitted = false;
    int n = modes_used_[p];
    float cumulated = 0.0f;
    float nearest = std::numeric_limits<float>::infinity();  // min d^2/var over the tested background modes
    // Modes in decreasing weight. A pruned mode shortens the loop at once (n is its bound), so
    // the last mode is then not decayed this frame: MOG2's order, kept for agreement.
    for (int k = 0; k < n; ++k) {
      float w = keep * W[k] + prune;
      int moved = 0;
      if (!fitted) {
        const float var = V[k];
        float d[3];
        float d2 = 0.0f;
        for (int c = 0; c < C; ++c) {
          d[c] = M[k * C + c] - x[c];
          d2 += d[c] * d[c];
        }
        if (cumulated < TB) {
          if (d2 < Tb * var) background = true;
          if (kCosts) nearest = std::min(nearest, d2 / var);
        }
        if (d2 < Tg * var) {
          // The sample belongs to mode k: recursive update of weight, mean and variance
          // (Zivkovic 2004, eq. 5-7, with the ownership 1 for the nearest close mode).
          fitted = true;
          w += alpha;
          const float gain = alpha / w;
          for (int c = 0; c < C; ++c) M[k * C + c] -= gain * d[c];
          V[k] = std::min(std::max(var + gain * (d2 - var), var_lo), var_hi);
          // Only this mode's weight grew: bubble it up to its place.
          for (int i = k; i > 0 && !(w < W[i - 1]); --i, ++moved) swapSlots(i, i - 1);
        }
      }
      if (w < -prune) {  // weight driven below zero by the prior: the mode is dropped
        w = 0.0f;
        --n;
      }
      W[k - moved] = w;
      cumulated += w;
    }
    const float inv = std::abs(cumulated) > FLT_EPSILON ? 1.0f / cumulated : 0.0f;
    for (int k = 0; k < n; ++k) W[k] *= inv;

    if (!fitted && alpha > 0.0f) {
      // No mode explains the sample: a new one (replacing the weakest when all K are used).
      const int m = n == K ? K - 1 : n++;
      if (n == 1) {
        W[m] = 1.0f;
      } else {
        W[m] = alpha;
        for (int i = 0; i < n - 1; ++i) W[i] *= keep;
      }
      for (int c = 0; c < C; ++c) M[m * C + c] = x[c];
      V[m] = options_.var_init;
      for (int i = n - 1; i > 0 && !(alpha < W[i - 1]); --i) swapSlots(i, i - 1);
    }
    modes_used_[p] = static_cast<std::uint8_t>(n);
    // Shadow test on the updated model, only where no mode explained the sample: the modes in
    // decreasing weight until their cumulated weight passes TB (each tested before its weight
    // is added, as MOG2 does).
    if (!background && options_.detect_shadows) {
      float tested = 0.0f;
      for (int k = 0; k < n; ++k) {
        float num = 0.0f, den = 0.0f;
        for (int c = 0; c < C; ++c) {
          num += x[c] * M[k * C + c];
          den += M[k * C + c] * M[k * C + c];
        }
        if (den == 0.0f) break;
        if (num <= den && num >= options_.shadow_tau * den) {
          const float a = num / den;
          float d2a = 0.0f;
          for (int c = 0; c < C; ++c) {
            const float e = a * M[k * C + c] - x[c];
            d2a += e * e;
          }
          if (kCosts) nearest = std::min(nearest, d2a / (V[k] * a * a));
          if (d2a < Tb * V[k] * a * a) {
            background = true;  // a shadow: background in the mask
            ++shadows;
            break;
          }
        }
        tested += W[k];
        if (tested > TB) break;
      }
    }
    mask.labels[p] = background ? 0 : 1;

    if (kCosts) {
      float cost = 0.5f * nearest;
      // d^2 < Tb var and d^2 / var < Tb can round apart at the threshold: keep the cost on the
      // side of the mask's decision, so that the MRF without smoothing returns the mask.
      if (background && !(cost < fg_cost)) cost = std::nextafter(fg_cost, 0.0f);
      if (!background && !(cost > fg_cost)) cost = std::nextafter(fg_cost, std::numeric_limits<float>::infinity());
      costs->background[p] = cost;
    }
  }
  };
  using One = std::integral_constant<int, 1>;
  using Three = std::integral_constant<int, 3>;
  if (channels_ == 3)
    costs ? pixels(Three{}, std::true_type{}) : pixels(Three{}, std::false_type{});
  else
    costs ? pixels(One{}, std::true_type{}) : pixels(One{}, std::false_type{});
  last_shadows_ = shadows;
  return mask;
}

}  // namespace slam::detection
