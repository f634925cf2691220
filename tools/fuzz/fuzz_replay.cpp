// Fuzz target: the reader of recorded folders (sim::RecordedRun, `slambot replay`), then the
// scenario's estimator on what it accepted (sim::replayFolder). A folder the reader accepts must
// run to a result (diverged is a result) without a crash, an exception other than RecordError or
// undefined behaviour.
//
// Input: the files of one folder, each introduced by a line "@@ NAME" and running to the next
// such line; NAME is one of the files `slambot simulate` writes that replay reads (others are
// skipped). A first line "@scenario NAME" picks the scenario whose estimator runs (straight:
// bearing-only trackers, the default; room_static: MonoSLAM with a 10-point known target) and
// the number of known-target points the reader is told. The estimator runs only on folders of
// at most 40 frames, to keep executions fast.
//
// The files go into a folder of the process's own under the temporary directory, emptied
// before each input and removed at exit.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "sim/replay/replay.hpp"
#include "sim/scenario_loader.hpp"

#ifndef SLAMBOT_SOURCE_DIR
#error "SLAMBOT_SOURCE_DIR must name the source tree (the scenarios are read from it)"
#endif

namespace fs = std::filesystem;

namespace {

std::map<std::string, sim::Scenario> g_scenarios;
fs::path g_folder;

void removeFolder() {
  std::error_code ec;
  fs::remove_all(g_folder, ec);
}

const std::set<std::string> kFiles = {"measurements.csv", "truth_cam_state.csv", "truth_cam.tum",
                                      "imu.csv",          "truth_points.csv",    "truth_objects.csv",
                                      "velocity.csv",     "stereo_measurements.csv"};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  for (const char* name : {"straight", "room_static"}) {
    const std::string path = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
    sim::LoadResult r = sim::loadScenarioFile(path);
    if (!r.ok()) {
      std::fprintf(stderr, "fuzz_replay: cannot load %s\n", path.c_str());
      std::abort();
    }
    g_scenarios.emplace(name, *r.scenario);
  }
  g_folder = fs::temp_directory_path() / ("slambot-fuzz-replay-" + std::to_string(::getpid()));
  std::atexit(removeFolder);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  removeFolder();
  fs::create_directories(g_folder);

  // Split the input into its files.
  std::string scenario = "straight";
  std::map<std::string, std::string> files;
  std::string* current = nullptr;
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    const bool last = end == std::string::npos;
    if (last) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (first && line.rfind("@scenario ", 0) == 0) {
      const std::string name = line.substr(10);
      if (g_scenarios.count(name)) scenario = name;
    } else if (line.rfind("@@ ", 0) == 0) {
      const std::string name = line.substr(3);
      current = kFiles.count(name) ? &files[name] : nullptr;
      if (current) current->clear();
    } else if (current) {
      *current += line;
      if (!last) *current += '\n';
    }
    first = false;
    pos = end + 1;
  }
  for (const auto& [name, bytes] : files) {
    std::ofstream out(g_folder / name, std::ios::binary);
    out << bytes;
  }

  const sim::Scenario& s = g_scenarios.at(scenario);
  const int targets = static_cast<int>(s.world.target.points.size());
  try {
    sim::RecordedRun run(g_folder.string(), targets, s.sensor.id);
    // Walk the events and the truth as the run loop does.
    while (!run.done()) {
      for (const slam::SensorEvent& e : run.next()) (void)e;
      Eigen::Matrix<double, 6, 1> y;
      int object = -1;
      for (const slam::FeatureMeasurement& m : run.measurements().features) (void)run.feature(m.id, &y, &object);
    }
    if (!run.hasTruth() || run.frameCount() > 40) return 0;
  } catch (const sim::RecordError&) {
    return 0;  // refused with a message naming the file and line: the expected outcome
  }
  try {
    sim::RunOptions o;
    const sim::RunResult r = sim::replayFolder(s, g_folder.string(), o);
    (void)sim::runSummary(s, r);
  } catch (const sim::RecordError&) {
    // The estimator cannot run on this folder (said with the reason).
  }
  return 0;
}
