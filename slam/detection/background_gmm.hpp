#pragma once
// Per-pixel adaptive Gaussian-mixture background model (Zivkovic, ICPR 2004; Zivkovic and van
// der Heijden, Pattern Recognition Letters 27(7), 2006): up to K isotropic Gaussians per pixel,
// the number of modes chosen online by the complexity-reduction prior. The update follows the
// order of OpenCV's BackgroundSubtractorMOG2 step for step, shadow test included, so that on a
// static camera the two masks agree (tests/slam/test_background_gmm.cpp, docs/detection.md);
// unlike MOG2 it also returns, per pixel, the cost the MRF needs (the background's negative
// log-likelihood, see BackgroundCosts) and exposes its modes so that a moving camera can warp them.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "slam/detection/image_u8.hpp"

namespace slam::detection {

struct GmmOptions {
  int max_modes = 5;                  ///< K, Gaussians per pixel (MOG2 nmixtures, 5)
  int history = 500;                  ///< frames: learning rate 1 / min(2 n, history) after n frames (MOG2 history)
  float var_threshold = 16.0f;        ///< Tb: squared Mahalanobis distance below which a pixel is background (4 sigma)
  float var_threshold_gen = 9.0f;     ///< Tg: squared distance below which a sample updates a mode (3 sigma)
  float background_ratio = 0.9f;      ///< TB: the heaviest modes whose weights sum below it form the background
  float var_init = 15.0f;             ///< variance of a new mode [grey levels^2]
  float var_min = 4.0f;               ///< lower bound of a mode's variance [grey levels^2]
  float var_max = 75.0f;              ///< upper bound of a mode's variance [grey levels^2]
  float complexity_reduction = 0.05f; ///< c_T, the Dirichlet prior that prunes weak modes (0: Stauffer-Grimson)
  /// Learning rate; < 0 uses the history schedule above (MOG2's default, learningRate = -1).
  double learning_rate = -1.0;
  /// Shadow test (Prati, Mikic, Trivedi and Cucchiara, PAMI 25(7), 2003, as MOG2 does it): a
  /// pixel no background mode explains but that is a darker copy of one, x = a mu with
  /// tau <= a <= 1 within the variance threshold, is a shadow and labelled background. MOG2's default.
  bool detect_shadows = true;
  float shadow_tau = 0.5f;  ///< tau: the darkest a shadow may be, as a fraction of the background (MOG2 0.5)
};

/// Per-pixel data costs for the MAP-MRF labelling, both in units of negative log-likelihood.
/// background[p] = 0.5 min_k d_k^2 / var_k over the background modes that MOG2 tests (those
/// before the first mode the sample fits, while the cumulated weight is below TB): the exponent
/// of the nearest background Gaussian, its normalisation left out. The foreground cost is the
/// constant 0.5 Tb (GmmOptions::var_threshold), so that background[p] < 0.5 Tb exactly when MOG2
/// calls the pixel background, and an MRF without smoothing returns MOG2's mask. A shadow pixel
/// (GmmOptions::detect_shadows) has the same form of cost for the darkened mode, 0.5 |a mu - x|^2 /
/// (a^2 var), so shadows count as background. A pixel with no background mode yet has +infinity.
struct BackgroundCosts {
  int width = 0;
  int height = 0;
  std::vector<float> background;  ///< per pixel, row-major
  float foreground = 8.0f;        ///< 0.5 Tb
};

class BackgroundGmm {
 public:
  explicit BackgroundGmm(const GmmOptions& options = {});

  /// Update the model with `image` and return its foreground mask (1 where no background mode
  /// explains the pixel). The first frame, or a frame of another size or channel count, starts
  /// a new model. `costs`, when given, receives the MRF data costs of this frame (computed from
  /// the model before this frame's update, as the mask is).
  LabelImage apply(const ImageU8& image, BackgroundCosts* costs = nullptr);

  /// Carry the model into a new view: pixel x of the new view takes the mixture of the pixel
  /// nearest to H_new_old^-1 x in the old view (slam/detection/motion_compensation.hpp gives
  /// H); a pixel whose source falls outside the old image starts without modes (foreground
  /// until learnt). Returns how many pixels were uncovered so. No-op before the first frame.
  long warp(const Eigen::Matrix3d& H_new_old);
  /// The same for any correspondence: new pixel q takes the mixture of the old pixel nearest to
  /// source[q] (row-major over the model's size; NaN or outside: uncovered, no modes).
  long warp(const std::vector<Eigen::Vector2d>& source);

  /// Pixels the last apply() found to be shadows (labelled background in its mask).
  long lastShadowPixels() const { return last_shadows_; }

  /// Frames seen since the model was (re)started.
  int frames() const { return frames_; }
  const GmmOptions& options() const { return options_; }
  /// Modes in use at pixel p.
  int modes(std::size_t p) const { return modes_used_[p]; }

 private:
  void reset(const ImageU8& image);

  GmmOptions options_;
  int width_ = 0, height_ = 0, channels_ = 0;
  int frames_ = 0;
  long last_shadows_ = 0;
  // Per pixel, max_modes slots, sorted by decreasing weight: weight and variance, and the means.
  std::vector<float> weight_;
  std::vector<float> variance_;
  std::vector<float> mean_;
  std::vector<std::uint8_t> modes_used_;
};

}  // namespace slam::detection
