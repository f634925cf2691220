#include "sim/eval/trajectory.hpp"

#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "slam/geometry/quaternion.hpp"

namespace sim::eval {

std::string ReadError::str() const {
  std::ostringstream s;
  s << file;
  if (line > 0) s << ":" << line;
  s << ": " << message;
  return s.str();
}

namespace {

// Splits a line on spaces/tabs (and a trailing '\r') into tokens.
std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parseNumber(const std::string& tok, double* v) {
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(tok.c_str(), &end);
  return end != tok.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(*v);
}

// Reads the numeric rows of a file: skips blank and '#' lines, checks the column count and
// that every column is a finite number. `describe` names the expected layout for messages.
bool readRows(const std::string& path, std::size_t columns, const char* describe,
              std::vector<std::pair<int, std::vector<double>>>* rows, ReadError* err) {
  err->file = path;
  err->line = 0;
  std::ifstream in(path);
  if (!in) {
    err->message = "cannot open the file";
    return false;
  }
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto tok = tokens(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    err->line = n;
    if (tok.size() != columns) {
      err->message = "expected " + std::to_string(columns) + " columns (" + describe + "), found " +
                     std::to_string(tok.size());
      return false;
    }
    std::vector<double> v(columns);
    for (std::size_t c = 0; c < columns; ++c) {
      if (!parseNumber(tok[c], &v[c])) {
        err->message = "column " + std::to_string(c + 1) + ": expected a finite number, found '" + tok[c] + "'";
        return false;
      }
    }
    rows->emplace_back(n, std::move(v));
  }
  if (in.bad()) {
    err->line = 0;
    err->message = "read error";
    return false;
  }
  if (rows->empty()) {
    err->line = 0;
    err->message = std::string("no poses found (expected lines of ") + describe + ")";
    return false;
  }
  return true;
}

}  // namespace

bool readTum(const std::string& path, Trajectory* out, ReadError* err) {
  std::vector<std::pair<int, std::vector<double>>> rows;
  if (!readRows(path, 8, "t tx ty tz qx qy qz qw", &rows, err)) return false;
  Trajectory traj;
  traj.t.reserve(rows.size());
  traj.poses.reserve(rows.size());
  for (const auto& [n, v] : rows) {
    const slam::Vec4 q_wxyz(v[7], v[4], v[5], v[6]);
    const double norm = q_wxyz.norm();
    if (!(norm > 1e-12)) {
      err->line = n;
      err->message = "quaternion qx qy qz qw is zero; expected a unit quaternion";
      return false;
    }
    slam::SE3 T;
    T.R = slam::quatToRotation(q_wxyz / norm);
    T.t = slam::Vec3(v[1], v[2], v[3]);
    traj.t.push_back(v[0]);
    traj.poses.push_back(T);
  }
  *out = std::move(traj);
  return true;
}

namespace {

// KITTI rows with `first` leading columns before the 12 of [R | t].
bool readKittiRows(const std::string& path, bool timed, Trajectory* out, ReadError* err) {
  std::vector<std::pair<int, std::vector<double>>> rows;
  const std::size_t first = timed ? 1 : 0;
  if (!readRows(path, 12 + first,
                timed ? "t r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz" : "r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz",
                &rows, err))
    return false;
  Trajectory traj;
  traj.poses.reserve(rows.size());
  for (const auto& row : rows) {
    const auto& v = row.second;
    if (timed && !traj.t.empty() && !(v[0] > traj.t.back())) {
      err->line = row.first;
      err->message = "times must increase: " + std::to_string(v[0]) + " after " + std::to_string(traj.t.back());
      return false;
    }
    slam::SE3 T;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T.R(r, c) = v[first + 4 * r + c];
      T.t(r) = v[first + 4 * r + 3];
    }
    if (timed) traj.t.push_back(v[0]);
    traj.poses.push_back(T);
  }
  *out = std::move(traj);
  return true;
}

}  // namespace

bool readKitti(const std::string& path, Trajectory* out, ReadError* err) { return readKittiRows(path, false, out, err); }

bool readKittiTimed(const std::string& path, Trajectory* out, ReadError* err) {
  return readKittiRows(path, true, out, err);
}

std::string kittiLine(const slam::SE3& T) {
  std::string line;
  char buf[32];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", c < 3 ? T.R(r, c) : T.t(r));
      if (!line.empty()) line += ' ';
      line += buf;
    }
  return line + "\n";
}

std::string tumLine(double t, const slam::SE3& T) {
  const Eigen::Vector4d q = slam::toTumOrder(slam::rotationToQuat(T.R));
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.9f %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", t, T.t.x(), T.t.y(), T.t.z(),
                q[0], q[1], q[2], q[3]);
  return buf;
}

std::string ovEvalLine(double t, const slam::SE3& T, const Eigen::Matrix<double, 6, 6>& P_pose) {
  std::string line = tumLine(t, T);
  line.pop_back();  // the newline
  char buf[64];
  for (int block : {3, 0})  // orientation first, then position: the format's order
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        std::snprintf(buf, sizeof buf, " %.17g", P_pose(block + i, block + j));
        line += buf;
      }
  return line + "\n";
}

}  // namespace sim::eval
