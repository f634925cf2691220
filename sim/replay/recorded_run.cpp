#include "sim/replay/recorded_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "sim/output_dir.hpp"
#include "slam/geometry/quaternion.hpp"

namespace fs = std::filesystem;

namespace sim {

namespace {

// The rows of one CSV file of the folder, with the file's name for messages.
struct Table {
  std::string path;
  std::vector<std::string> names;  // column names
  std::vector<CsvRow> rows;

  std::string at(const CsvRow& r, std::size_t c) const {
    return path + ":" + std::to_string(r.line) + ": column " + names[c];
  }
  double real(const CsvRow& r, std::size_t c, bool finite = true) const {
    const std::string& cell = r.cells[c];
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    if (cell.empty() || *end != '\0') throw RecordError(at(r, c) + ": expected a number, got '" + cell + "'");
    if (finite && !std::isfinite(v)) throw RecordError(at(r, c) + ": expected a finite number, got '" + cell + "'");
    return v;
  }
  int integer(const CsvRow& r, std::size_t c, long lo) const {
    const std::string& cell = r.cells[c];
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(cell.c_str(), &end, 10);
    if (cell.empty() || *end != '\0' || errno != 0 || v < lo || v > 2147483647L)
      throw RecordError(at(r, c) + ": expected an integer >= " + std::to_string(lo) + ", got '" + cell + "'");
    return static_cast<int>(v);
  }
};

// Read `name` in the folder; its header must be exactly `header`.
Table readTable(const fs::path& folder, const std::string& name, const std::string& header) {
  Table t;
  t.path = (folder / name).string();
  std::ifstream in(t.path);
  if (!in) throw RecordError(t.path + ": cannot open (expected a file of `slambot simulate`, docs/replay.md)");
  std::string first;
  std::getline(in, first);
  if (!first.empty() && first.back() == '\r') first.pop_back();
  if (first != header) throw RecordError(t.path + ":1: expected the header '" + header + "', got '" + first + "'");
  t.names = splitCsvLine(header);
  try {
    t.rows = readCsvRows(t.path, t.names.size(), name);
  } catch (const std::runtime_error& e) {
    throw RecordError(e.what());
  }
  return t;
}

}  // namespace

RecordedRun::RecordedRun(const std::string& folder_name, int targets, int camera) {
  const fs::path folder(folder_name);
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw RecordError(folder_name + ": not a folder (expected one that `slambot simulate --out` wrote)");

  // Frames and the camera's truth.
  std::map<int, std::size_t> frame_at;  // frame index -> position in frames_
  if (fs::exists(folder / "truth_cam_state.csv", ec)) {
    const Table t = readTable(folder, "truth_cam_state.csv",
                              "frame,t,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz,vx,vy,vz,wx,wy,wz");
    for (const CsvRow& r : t.rows) {
      RecordedFrame f;
      f.frame.index = t.integer(r, 0, 0);
      f.frame.t = f.camera.t = t.real(r, 1);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) f.camera.T_wc.R(i, j) = t.real(r, static_cast<std::size_t>(2 + 3 * i + j));
      for (int i = 0; i < 3; ++i) {
        f.camera.T_wc.t(i) = t.real(r, static_cast<std::size_t>(11 + i));
        f.camera.v_w(i) = t.real(r, static_cast<std::size_t>(14 + i));
        f.camera.omega_c(i) = t.real(r, static_cast<std::size_t>(17 + i));
      }
      if (!frames_.empty() && !(f.frame.index > frames_.back().frame.index && f.frame.t > frames_.back().frame.t))
        throw RecordError(t.at(r, 0) + ": frames must increase in index and time");
      frame_at[f.frame.index] = frames_.size();
      frames_.push_back(std::move(f));
    }
    has_truth_ = true;
  } else if (fs::exists(folder / "truth_cam.tum", ec)) {
    // Another tool's truth: the pose only, at the precision it was written with.
    const std::string path = (folder / "truth_cam.tum").string();
    std::ifstream in(path);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ss(line);
      double v[8];
      for (double& x : v)
        if (!(ss >> x)) throw RecordError(path + ":" + std::to_string(n) + ": expected 't tx ty tz qx qy qz qw'");
      RecordedFrame f;
      f.frame.index = static_cast<int>(frames_.size());
      f.frame.t = f.camera.t = v[0];
      f.camera.T_wc.t = Eigen::Vector3d(v[1], v[2], v[3]);
      f.camera.T_wc.R = slam::quatToRotation(slam::Vec4(v[7], v[4], v[5], v[6]).normalized());
      frame_at[f.frame.index] = frames_.size();
      frames_.push_back(std::move(f));
    }
    has_truth_ = !frames_.empty();
  }

  // Measurements.
  const Table m = readTable(folder, "measurements.csv", "frame,t,id,u,v,sigma");
  int last_frame = -1, last_id = -1;
  for (const CsvRow& r : m.rows) {
    const int index = m.integer(r, 0, 0);
    const double t = m.real(r, 1);
    const int id = m.integer(r, 2, 0);
    slam::FeatureMeasurement fm;
    fm.id = id;
    fm.uv = Eigen::Vector2d(m.real(r, 3), m.real(r, 4));
    fm.sigma = m.real(r, 5);
    if (!(fm.sigma > 0.0)) throw RecordError(m.at(r, 5) + ": expected a standard deviation > 0");
    if (index < last_frame || (index == last_frame && id <= last_id))
      throw RecordError(m.at(r, 0) + ": rows must be sorted by frame, then by id, without repeats");
    last_frame = index;
    last_id = id;
    auto it = frame_at.find(index);
    if (it == frame_at.end()) {
      if (has_truth_) throw RecordError(m.at(r, 0) + ": frame " + std::to_string(index) + " has no camera truth");
      if (!frames_.empty() && !(t > frames_.back().frame.t))
        throw RecordError(m.at(r, 1) + ": frame times must increase");
      RecordedFrame f;
      f.frame.index = index;
      f.frame.t = f.camera.t = t;
      it = frame_at.emplace(index, frames_.size()).first;
      frames_.push_back(std::move(f));
    } else if (std::abs(frames_[it->second].frame.t - t) > 1e-6) {
      throw RecordError(m.at(r, 1) + ": time differs from the camera truth's for frame " + std::to_string(index));
    }
    frames_[it->second].frame.features.push_back(fm);
  }
  if (frames_.empty()) throw RecordError(m.path + ": no frames (no measurements and no camera truth)");
  for (RecordedFrame& f : frames_) f.frame.sensor = camera;

  // IMU samples (imu.csv: inertial; velocity.csv: body velocities): each goes with the first
  // frame at or after it, before that frame's camera event.
  for (const bool velocity : {false, true}) {
    const std::string name = velocity ? "velocity.csv" : "imu.csv";
    if (!fs::exists(folder / name, ec)) continue;
    const Table u = readTable(folder, name, velocity ? "t,sensor,vx,vy,vz,wx,wy,wz" : "t,sensor,ax,ay,az,gx,gy,gz");
    std::size_t f = 0;
    double last_t = -INFINITY;
    for (const CsvRow& r : u.rows) {
      RecordedImu s;
      s.sample.t = u.real(r, 0);
      s.sensor = u.integer(r, 1, 0);
      if (s.sensor == camera)
        throw RecordError(u.at(r, 1) + ": sensor " + std::to_string(camera) + " is the camera's id");
      if (s.sample.t < last_t) throw RecordError(u.at(r, 0) + ": samples must be in time order");
      last_t = s.sample.t;
      for (int i = 0; i < 3; ++i) {
        s.sample.accel_b(i) = u.real(r, static_cast<std::size_t>(2 + i));
        s.sample.gyro_b(i) = u.real(r, static_cast<std::size_t>(5 + i));
      }
      if (velocity) {
        s.velocity = true;
        s.body.t = s.sample.t;
        s.body.v_b = s.sample.accel_b;
        s.body.w_b = s.sample.gyro_b;
      }
      while (f < frames_.size() && frames_[f].frame.t < s.sample.t) ++f;
      if (f == frames_.size())
        throw RecordError(u.at(r, 0) + ": t = " + r.cells[0] +
                          " is after the last camera frame; a sample goes with the first frame at or after it, "
                          "so trim the file");
      frames_[f].imu.push_back(s);
      ++imu_samples_;
    }
  }
  for (RecordedFrame& fr : frames_)
    std::stable_sort(fr.imu.begin(), fr.imu.end(),
                     [](const RecordedImu& a, const RecordedImu& b) { return a.sample.t < b.sample.t; });

  // Stereo observations: a StereoFrame after the camera frame of the same index.
  if (fs::exists(folder / "stereo_measurements.csv", ec)) {
    const Table st = readTable(folder, "stereo_measurements.csv", "frame,t,id,ul,vl,ur,vr,sigma");
    int last_frame = -1, last_id = -1;
    for (const CsvRow& r : st.rows) {
      const int index = st.integer(r, 0, 0);
      const double t = st.real(r, 1);
      slam::StereoFeature f;
      f.id = st.integer(r, 2, 0);
      for (int i = 0; i < 4; ++i) f.z(i) = st.real(r, static_cast<std::size_t>(3 + i));
      f.sigma = st.real(r, 7);
      if (!(f.sigma > 0.0)) throw RecordError(st.at(r, 7) + ": expected a standard deviation > 0");
      if (index < last_frame || (index == last_frame && f.id <= last_id))
        throw RecordError(st.at(r, 0) + ": rows must be sorted by frame, then by id, without repeats");
      last_frame = index;
      last_id = f.id;
      const auto it = frame_at.find(index);
      if (it == frame_at.end())
        throw RecordError(st.at(r, 0) + ": frame " + std::to_string(index) + " is not a frame of measurements.csv");
      RecordedFrame& fr = frames_[it->second];
      if (std::abs(fr.frame.t - t) > 1e-6)
        throw RecordError(st.at(r, 1) + ": time differs from frame " + std::to_string(index) + "'s");
      if (!fr.stereo) {
        fr.stereo.emplace();
        fr.stereo->index = index;
        fr.stereo->t = fr.frame.t;
      }
      fr.stereo->features.push_back(f);
    }
    // A frame without a row still gets its (empty) stereo frame, as the simulator gives it.
    for (RecordedFrame& fr : frames_)
      if (!fr.stereo) {
        fr.stereo.emplace();
        fr.stereo->index = fr.frame.index;
        fr.stereo->t = fr.frame.t;
      }
  }

  // Points and objects.
  std::set<int> moving_ids;
  if (fs::exists(folder / "truth_points.csv", ec)) {
    const Table p = readTable(folder, "truth_points.csv", "id,object,frame,t,x,y,z");
    for (const CsvRow& r : p.rows) {
      const int id = p.integer(r, 0, 0);
      const int object = p.integer(r, 1, -1);
      const Eigen::Vector3d x(p.real(r, 4), p.real(r, 5), p.real(r, 6));
      if (object < 0) {
        if (id != static_cast<int>(statics_.size()))
          throw RecordError(p.at(r, 0) + ": static points must come first, ids 0, 1, 2, ...");
        statics_.push_back(x);
        continue;
      }
      const int index = p.integer(r, 2, 0);
      const auto it = frame_at.find(index);
      if (it == frame_at.end()) throw RecordError(p.at(r, 2) + ": frame " + std::to_string(index) + " is not a frame");
      frames_[it->second].moving[id] = MovingPoint{object, x};
      moving_ids.insert(id);
    }
  }
  if (fs::exists(folder / "truth_objects.csv", ec)) {
    const Table o = readTable(folder, "truth_objects.csv", "frame,t,object,name,x,y,yaw,vx,vy,yaw_rate");
    for (const CsvRow& r : o.rows) {
      const int index = o.integer(r, 0, 0);
      const int object = o.integer(r, 2, 0);
      const auto it = frame_at.find(index);
      if (it == frame_at.end()) throw RecordError(o.at(r, 0) + ": frame " + std::to_string(index) + " is not a frame");
      std::vector<ObjectTruth>& objs = frames_[it->second].objects;
      if (object != static_cast<int>(objs.size()))
        throw RecordError(o.at(r, 2) + ": objects of a frame must be listed 0, 1, 2, ...");
      ObjectTruth ot;
      ot.p_w = Eigen::Vector2d(o.real(r, 4), o.real(r, 5));
      ot.v_w = Eigen::Vector2d(o.real(r, 7), o.real(r, 8));
      ot.yaw_rate = o.real(r, 9);
      objs.push_back(ot);
    }
  }
  if (targets > static_cast<int>(statics_.size()))
    throw RecordError(folder_name + ": the scenario has " + std::to_string(targets) +
                      " known-target points but truth_points.csv lists " + std::to_string(statics_.size()) +
                      " static points");
  ids_.targets = targets;
  ids_.statics = static_cast<int>(statics_.size());
  ids_.object_features = moving_ids.empty() ? 0 : *moving_ids.rbegin() - ids_.statics + 1;
  if (!moving_ids.empty() && *moving_ids.begin() < ids_.statics)
    throw RecordError(folder_name + "/truth_points.csv: a moving point has the id of a static point");
}

const std::vector<slam::SensorEvent>& RecordedRun::next() {
  cur_ = next_++;
  events_.clear();
  for (const RecordedImu& s : frames_[cur_].imu) {
    if (s.velocity)
      events_.push_back(slam::SensorEvent{s.sample.t, s.sensor, s.body});
    else
      events_.push_back(slam::SensorEvent{s.sample.t, s.sensor, s.sample});
  }
  slam::SensorEvent e;
  e.t = frames_[cur_].frame.t;
  e.sensor = frames_[cur_].frame.sensor;
  e.data = frames_[cur_].frame;
  events_.push_back(std::move(e));
  if (frames_[cur_].stereo)
    events_.push_back(slam::SensorEvent{frames_[cur_].frame.t, frames_[cur_].frame.sensor, *frames_[cur_].stereo});
  return events_;
}

bool RecordedRun::feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const {
  *object = -1;
  switch (ids_.kind(id)) {
    case FeatureIdLayout::Kind::Target:
    case FeatureIdLayout::Kind::Static:
      y->head<3>() = statics_[static_cast<std::size_t>(id)];
      y->tail<3>().setZero();
      return true;
    case FeatureIdLayout::Kind::ObjectFeature: {
      const RecordedFrame& f = frames_[cur_];
      const auto it = f.moving.find(id);
      if (it == f.moving.end()) return false;
      const MovingPoint& mp = it->second;
      if (mp.object >= static_cast<int>(f.objects.size())) return false;
      const ObjectTruth& o = f.objects[static_cast<std::size_t>(mp.object)];
      // Planar rigid motion, as the simulator computes it: v = v_centre + yaw_rate e_z x (p - centre).
      const Eigen::Vector3d r(mp.p_w.x() - o.p_w.x(), mp.p_w.y() - o.p_w.y(), 0.0);
      y->head<3>() = mp.p_w;
      y->tail<3>() = Eigen::Vector3d(o.v_w.x(), o.v_w.y(), 0.0) + o.yaw_rate * Eigen::Vector3d::UnitZ().cross(r);
      *object = mp.object;
      return true;
    }
    default:
      return false;
  }
}

}  // namespace sim
