#pragma once
// Moving-object masks from a moving camera, given its pose each frame (the SLAM estimate, or
// the truth in a mode that names it): each frame is brought into a reference view by the
// homography of the camera's motion since that view (rotation alone, or the ground plane z = 0
// of the world), the background model (GMM, then ICM or graph cut) runs in the reference view
// and its labels are brought back. When the camera has turned or moved too far from the
// reference, the current view becomes the new reference and the model is carried into it once
// (BackgroundGmm::warp). docs/detection.md, section 6.

#include <Eigen/Core>

#include "slam/detection/background_gmm.hpp"
#include "slam/detection/image_u8.hpp"
#include "slam/detection/mrf_labelling.hpp"
#include "slam/detection/segmentation_pipeline.hpp"

namespace slam::detection {

/// How a frame is registered to the reference view.
enum class Compensation {
  kNone,      ///< not at all: the static-camera model on the raw frames (the baseline)
  kRotation,  ///< H = K R K^-1: exact for a rotating camera or points at infinity
  kGround,    ///< the homography of the world's ground plane z = 0 (exact on the floor)
  /// Per pixel through a depth map of each frame (depth along the optical axis): exact for the
  /// static scene wherever the depth is right. Needs the depth given to process() (a known scene).
  kDepth,
};

/// "none", "rotation", "ground", "depth"; parseCompensation is its inverse (false for another name).
const char* compensationName(Compensation c);
bool parseCompensation(const std::string& name, Compensation* out);

struct MovingObjectMaskOptions {
  GmmOptions gmm;
  Labelling labelling = Labelling::kIcm;  ///< gmm (per pixel), icm or graphcut
  MrfOptions mrf;
  Compensation compensation = Compensation::kGround;
  /// A new reference view when the camera has turned more than this from the current one
  /// [deg]; typical 3-10 (the strip the reference does not cover grows as fx tan(angle)).
  double new_reference_deg = 5.0;
  /// ... or moved more than this [m] (parallax off the ground plane grows with it); typical 0.1-0.3.
  double new_reference_m = 0.15;
  /// The mask used for features is the labelling dilated by a square of this half-width [px],
  /// so that corners on an object's silhouette count as inside; 0: the labelling itself.
  int dilate_px = 2;
  /// Connected parts of the labelling smaller than this are dropped (isolated misregistered
  /// texture, not objects) [px]; 0 keeps all.
  int min_area_px = 150;
  /// The image is smoothed by a (2 r + 1)-box, twice, before registration and the model: a
  /// texture near the pixel's size turns a registration error of a pixel into a full-contrast
  /// difference, which smoothing reduces; 0: none.
  int blur_px = 1;
};

/// What one frame did.
struct MaskFrameReport {
  bool new_reference = false;  ///< this frame became the reference view
  /// RMS grey-level difference between this frame brought into the reference view and the
  /// reference frame itself, over the pixels both see that neither labels foreground; NaN
  /// when there are none (the reference frame itself).
  double registration_rms = 0.0;
  long registration_pixels = 0;  ///< how many pixels that RMS is over
  long foreground_pixels = 0;    ///< labelled foreground in the current view (before dilation)
};

class MovingObjectMask {
 public:
  /// K: the intrinsic matrix of the camera whose images are given.
  MovingObjectMask(const Eigen::Matrix3d& K, const MovingObjectMaskOptions& options);

  /// The labels of `image` (1 channel or 3) in its own view, taken at camera pose
  /// (R_wc, t_wc) (p_w = R_wc p_c + t_wc, OpenCV camera axes). Pixels the reference view does
  /// not cover, or that the model has not learnt yet, are background. `depth_m`: per pixel of
  /// `image`, the depth along the optical axis [m] (+inf: at infinity); needed by kDepth only.
  const LabelImage& process(const ImageU8& image, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc,
                            const std::vector<float>* depth_m = nullptr);

  const LabelImage& labels() const { return labels_; }    ///< the last labelling, current view
  const LabelImage& dilated() const { return dilated_; }  ///< the same dilated by dilate_px
  /// True if pixel (u, v) (pixel centres at integers) lies in the dilated mask; false outside the image.
  bool inside(double u, double v) const;
  const MaskFrameReport& report() const { return report_; }
  const MovingObjectMaskOptions& options() const { return options_; }

 private:
  /// H_cur_ref: x_cur ~ H x_ref for the homography models (kDepth: rotation).
  Eigen::Matrix3d homography(const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc) const;
  /// Per pixel of view `from` (depth `depth` there, pose (R_wf, t_wf)), where it falls in view
  /// `to` (pose (R_wt, t_wt)); points at infinity by the rotation; NaN behind the camera.
  std::vector<Eigen::Vector2d> depthMap(const std::vector<float>& depth, const Eigen::Matrix3d& R_wf,
                                        const Eigen::Vector3d& t_wf, const Eigen::Matrix3d& R_wt,
                                        const Eigen::Vector3d& t_wt) const;

  Eigen::Matrix3d K_;
  MovingObjectMaskOptions options_;
  BackgroundGmm gmm_;
  GraphCutLabeller cut_;
  BackgroundCosts costs_;
  DataTerm data_;
  bool have_reference_ = false;
  Eigen::Matrix3d R_wr_ = Eigen::Matrix3d::Identity();  // the reference view's pose
  Eigen::Vector3d t_wr_ = Eigen::Vector3d::Zero();
  ImageU8 reference_image_;
  std::vector<float> reference_depth_;
  LabelImage reference_labels_;  // the labels of the reference frame, reference view
  LabelImage labels_, dilated_;
  MaskFrameReport report_;
};

/// The image smoothed by a (2 r + 1)-box (separable, borders clamped, rounded); r = 0: unchanged.
ImageU8 boxBlur(const ImageU8& in, int r);

/// The binary image dilated by a (2 r + 1)-square (separable max filter).
LabelImage dilateSquare(const LabelImage& in, int r);

}  // namespace slam::detection
