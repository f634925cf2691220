#include "sim/image_sensor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/truth/feature_ids.hpp"
#include "slam/geometry/pinhole.hpp"

namespace sim {

render::GlRendererOptions rendererOptions(const Scenario& s) {
  render::GlRendererOptions o;
  o.texture_seed = s.seed;
  o.texels_per_m = s.sensor.texels_per_m;
  return o;
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

slam::GrayImage greyFromRgb(const render::RenderedImage& image) {
  slam::GrayImage g;
  g.width = image.width;
  g.height = image.height;
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  g.pixels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned r = image.rgb[3 * i], gr = image.rgb[3 * i + 1], b = image.rgb[3 * i + 2];
    // 0.299, 0.587, 0.114 in units of 1/256 (77 + 150 + 29 = 256), rounded.
    g.pixels[i] = static_cast<std::uint8_t>((77u * r + 150u * gr + 29u * b + 128u) >> 8);
  }
  return g;
}

ImageSensor::ImageSensor(const Scenario& scenario, const World& world)
    : scenario_(scenario),
      renderer_(std::make_unique<render::GlRenderer>(scenario.camera.intrinsics, world.staticSolids(),
                                                     rendererOptions(scenario))) {}

ImageSensor::~ImageSensor() = default;

ImageTrackTruth* ImageSensor::trackMutable(int id) {
  const auto it = std::lower_bound(tracks_.begin(), tracks_.end(), id,
                                   [](const std::pair<int, ImageTrackTruth>& a, int b) { return a.first < b; });
  return it != tracks_.end() && it->first == id ? &it->second : nullptr;
}

const ImageTrackTruth* ImageSensor::track(int id) const {
  return const_cast<ImageSensor*>(this)->trackMutable(id);
}

const slam::GrayImage& ImageSensor::render(const World& world, const slam::SE3& T_wc) {
  const auto t0 = Clock::now();
  renderer_->render(world.scene(scenario_.camera.intrinsics, T_wc), &image_);
  grey_ = greyFromRgb(image_);
  render_seconds_ += since(t0);
  return grey_;
}

void ImageSensor::recordTruth(const World& world, int frame_index, const slam::SE3& T_wc,
                              const std::vector<slam::FeatureMeasurement>& measurements) {
  const slam::Pinhole& cam = scenario_.camera.intrinsics;
  truth_.clear();
  const auto& objects = world.objects();
  for (const slam::FeatureMeasurement& m : measurements) {
    if (!FeatureIdLayout::isImageTrack(m.id)) continue;
    ImageMeasurementTruth mt;
    mt.id = m.id;
    mt.uv = m.uv;
    Eigen::Vector3d p_w;
    int surface = -1;
    const bool ok = render::pixelTruth(image_, cam, T_wc, m.uv, &p_w, &surface);
    ImageTrackTruth* tr = trackMutable(m.id);
    if (!tr) {  // a detection: its truth is fixed now
      ImageTrackTruth nt;
      nt.known = ok;
      nt.first_frame = nt.last_frame = frame_index;
      if (ok) {
        nt.surface = surface;
        nt.object = render::surfaceObject(static_cast<std::uint16_t>(surface));
        nt.p = nt.object >= 0 ? slam::act(slam::inverse(objects[static_cast<std::size_t>(nt.object)].pose()), p_w) : p_w;
      }
      tracks_.emplace_back(m.id, nt);  // ids only grow: tracks_ stays sorted
      tr = &tracks_.back().second;
      mt.detection = true;
    }
    ++tr->measured;
    tr->last_frame = frame_index;
    mt.known = tr->known;
    mt.object = tr->object;
    if (tr->known) {
      const Eigen::Vector3d now =
          tr->object >= 0 ? slam::act(objects[static_cast<std::size_t>(tr->object)].pose(), tr->p) : tr->p;
      mt.uv_true = slam::projectWorld(cam, T_wc, now);
      mt.error_px = (m.uv - mt.uv_true).norm();
      if (!mt.detection) {
        mt.mismatch = !ok || surface != tr->surface || (p_w - now).norm() > kMismatchDistance;
        tr->mismatched += mt.mismatch ? 1 : 0;
      }
    }
    truth_.push_back(mt);
  }
}

bool ImageSensor::featureState(const World& world, int id, Eigen::Matrix<double, 6, 1>* y, int* object) const {
  const ImageTrackTruth* tr = track(id);
  if (!tr || !tr->known) return false;
  *object = tr->object;
  if (tr->object < 0) {
    y->head<3>() = tr->p;
    y->tail<3>().setZero();
    return true;
  }
  const ObjectState& o = world.objects()[static_cast<std::size_t>(tr->object)];
  const Eigen::Vector3d p = slam::act(o.pose(), tr->p);
  const Eigen::Vector3d r(p.x() - o.p_w.x(), p.y() - o.p_w.y(), 0.0);
  y->head<3>() = p;
  y->tail<3>() = Eigen::Vector3d(o.v_w.x(), o.v_w.y(), 0.0) + o.yaw_rate * Eigen::Vector3d::UnitZ().cross(r);
  return true;
}

}  // namespace sim
