// The compiled half of the Python package `slambot` (python/slambot/): scenario loading and
// validation, the simulation, one estimator run and a Monte Carlo batch, each returning numpy
// arrays and plain dicts. The library calls are the CLI's own (sim::loadScenarioFile,
// sim::runEstimator, sim::runBatch), so a run from Python is the run `slambot run` makes,
// file for file. Long calls release the GIL. docs/python.md.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/montecarlo.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/frame_metrics.hpp"
#include "sim/simulate_output.hpp"
#include "sim/simulation.hpp"

namespace py = pybind11;

namespace {

/// A scenario file (or override) with errors: every diagnostic, formatted as the CLI prints them.
struct ScenarioError : std::runtime_error {
  std::vector<std::string> lines;
  explicit ScenarioError(std::vector<std::string> l) : std::runtime_error(join(l)), lines(std::move(l)) {}
  static std::string join(const std::vector<std::string>& l) {
    std::string s;
    for (const std::string& x : l) s += (s.empty() ? "" : "\n") + x;
    return s;
  }
};

sim::Scenario fromLoad(const sim::LoadResult& r) {
  if (r.ok()) return *r.scenario;
  std::vector<std::string> lines;
  for (const sim::Diagnostic& d : r.errors) lines.push_back(sim::formatDiagnostic(d));
  if (lines.empty()) lines.push_back("scenario: not loaded (no diagnostic)");
  throw ScenarioError(lines);
}

py::object toPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// A float64 array of the given shape, filled by the caller through data().
py::array_t<double> doubles(std::vector<py::ssize_t> shape) { return py::array_t<double>(shape); }
py::array_t<std::int64_t> integers(std::vector<py::ssize_t> shape) { return py::array_t<std::int64_t>(shape); }
py::array_t<bool> booleans(std::vector<py::ssize_t> shape) { return py::array_t<bool>(shape); }

/// (n, 4, 4) homogeneous camera-to-world matrices.
template <class Get>
py::array_t<double> poseStack(std::size_t n, Get get) {
  py::array_t<double> a = doubles({static_cast<py::ssize_t>(n), 4, 4});
  double* p = a.mutable_data();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Matrix4d M = get(k).matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p[16 * k + 4 * r + c] = M(r, c);
  }
  return a;
}

/// The columns of metrics.csv, each an array over the frames (integers as int64).
py::dict metricsArrays(const std::vector<sim::FrameMetrics>& frames) {
  py::dict d;
  const auto n = static_cast<py::ssize_t>(frames.size());
  for (const sim::MetricsColumn& c : sim::metricsTable()) {
    if (c.integer) {
      py::array_t<std::int64_t> a = integers({n});
      for (py::ssize_t k = 0; k < n; ++k) a.mutable_data()[k] = frames[static_cast<std::size_t>(k)].*(c.integer);
      d[c.name] = a;
    } else {
      py::array_t<double> a = doubles({n});
      for (py::ssize_t k = 0; k < n; ++k) a.mutable_data()[k] = frames[static_cast<std::size_t>(k)].*(c.real);
      d[c.name] = a;
    }
  }
  return d;
}

py::dict simulate(const sim::Scenario& s, std::uint64_t run) {
  if (s.planar) throw std::invalid_argument("simulate: scenario '" + s.name + "' is a planar robot scenario (robot:); "
                                            "simulate() gives camera frames, run() runs a planar one");
  std::vector<double> t;
  std::vector<slam::SE3> poses;
  std::vector<double> v, omega;
  std::vector<std::int64_t> m_frame, m_id, m_object;
  std::vector<double> m_uv, m_uv_true, m_sigma, m_depth;
  std::vector<bool> m_moving, m_outlier;
  {
    py::gil_scoped_release nogil;
    sim::Simulation simulation(s, run);
    while (!simulation.done()) {
      const sim::SimFrame& f = simulation.step();
      t.push_back(f.t);
      poses.push_back(f.camera.T_wc);
      for (int i = 0; i < 3; ++i) v.push_back(f.camera.v_w[i]);
      for (int i = 0; i < 3; ++i) omega.push_back(f.camera.omega_c[i]);
      for (std::size_t k = 0; k < f.measurements.features.size(); ++k) {
        const slam::FeatureMeasurement& z = f.measurements.features[k];
        const render::MeasurementTruth& tr = f.truth.measurements[k];
        m_frame.push_back(f.index);
        m_id.push_back(z.id);
        m_uv.push_back(z.uv.x());
        m_uv.push_back(z.uv.y());
        m_sigma.push_back(z.sigma);
        m_uv_true.push_back(tr.uv_true.x());
        m_uv_true.push_back(tr.uv_true.y());
        m_depth.push_back(tr.depth);
        m_object.push_back(tr.object);
        m_moving.push_back(tr.moving);
        m_outlier.push_back(tr.outlier);
      }
    }
  }
  const auto nf = static_cast<py::ssize_t>(t.size());
  const auto nm = static_cast<py::ssize_t>(m_id.size());
  auto vec = [](const std::vector<double>& x, std::vector<py::ssize_t> shape) {
    py::array_t<double> a = doubles(shape);
    std::copy(x.begin(), x.end(), a.mutable_data());
    return a;
  };
  auto ivec = [](const std::vector<std::int64_t>& x) {
    py::array_t<std::int64_t> a = integers({static_cast<py::ssize_t>(x.size())});
    std::copy(x.begin(), x.end(), a.mutable_data());
    return a;
  };
  auto bvec = [](const std::vector<bool>& x) {
    py::array_t<bool> a = booleans({static_cast<py::ssize_t>(x.size())});
    std::copy(x.begin(), x.end(), a.mutable_data());
    return a;
  };
  py::dict meas;
  meas["frame"] = ivec(m_frame);
  meas["id"] = ivec(m_id);
  meas["uv"] = vec(m_uv, {nm, 2});
  meas["sigma"] = vec(m_sigma, {nm});
  meas["uv_true"] = vec(m_uv_true, {nm, 2});
  meas["depth"] = vec(m_depth, {nm});
  meas["object"] = ivec(m_object);
  meas["moving"] = bvec(m_moving);
  meas["outlier"] = bvec(m_outlier);
  py::dict d;
  d["t"] = vec(t, {nf});
  d["T_wc"] = poseStack(poses.size(), [&](std::size_t k) { return poses[k]; });
  d["v_w"] = vec(v, {nf, 3});
  d["omega_c"] = vec(omega, {nf, 3});
  d["measurements"] = meas;
  return d;
}

py::dict runOne(const sim::Scenario& s, std::uint64_t run, const std::optional<std::string>& out, bool force) {
  if (out) sim::checkOutputTarget(*out, force);  // before the run, as `slambot run` does
  sim::RunResult r;
  {
    py::gil_scoped_release nogil;
    sim::RunOptions o;
    o.run = run;
    o.record_trackers = out.has_value();
    r = sim::runEstimator(s, o);
    if (out) sim::writeRunDirectory(s, r, *out, force);
  }
  py::dict d;
  d["estimator"] = r.estimator;
  d["diverged"] = r.diverged;
  d["diverged_frame"] = r.diverged_frame;
  d["divergence"] = r.divergence;
  d["metrics"] = metricsArrays(r.frames);
  d["T_wc_true"] = poseStack(r.truth.size(), [&](std::size_t k) { return r.truth[k]; });
  d["T_wc_est"] = poseStack(r.estimate.size(), [&](std::size_t k) { return r.estimate[k].T_wc; });
  const auto ne = static_cast<py::ssize_t>(r.estimate.size());
  py::array_t<double> t_est = doubles({ne}), P = doubles({ne, 6, 6});
  for (py::ssize_t k = 0; k < ne; ++k) {
    const slam::CameraEstimate& e = r.estimate[static_cast<std::size_t>(k)];
    t_est.mutable_data()[k] = e.t;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) P.mutable_data()[36 * k + 6 * i + j] = e.P_pose(i, j);
  }
  d["t_est"] = t_est;
  d["P_pose"] = P;  // [dp ; dtheta], the NEES convention of docs/geometry.md
  const auto nl = static_cast<py::ssize_t>(r.final_landmarks.size());
  py::array_t<std::int64_t> l_id = integers({nl}), l_object = integers({nl});
  py::array_t<bool> l_euclidean = booleans({nl}), l_converged = booleans({nl});
  py::array_t<double> l_p = doubles({nl, 3}), l_P = doubles({nl, 3, 3}), l_true = doubles({nl, 3});
  for (py::ssize_t k = 0; k < nl; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const slam::LandmarkEstimate& e = r.final_landmarks[i];
    l_id.mutable_data()[k] = e.id;
    l_object.mutable_data()[k] = i < r.final_landmark_object.size() ? r.final_landmark_object[i] : -1;
    l_euclidean.mutable_data()[k] = e.euclidean;
    l_converged.mutable_data()[k] = e.converged;
    for (int a = 0; a < 3; ++a) {
      l_p.mutable_data()[3 * k + a] = e.euclidean ? e.p_w[a] : NAN;
      l_true.mutable_data()[3 * k + a] = i < r.final_landmark_truth.size() ? r.final_landmark_truth[i][a] : NAN;
      for (int b = 0; b < 3; ++b) l_P.mutable_data()[9 * k + 3 * a + b] = e.euclidean ? e.P_p(a, b) : NAN;
    }
  }
  py::dict lm;
  lm["id"] = l_id;
  lm["object"] = l_object;
  lm["euclidean"] = l_euclidean;
  lm["converged"] = l_converged;
  lm["p_w"] = l_p;
  lm["P_p"] = l_P;
  lm["p_w_true"] = l_true;
  d["landmarks"] = lm;
  d["summary"] = toPython(sim::runSummary(s, r));
  return d;
}

py::object runBatch(const sim::Scenario& s, int runs, const std::string& out, int jobs, bool force, bool resume,
                    const std::string& shard, const std::vector<std::string>& overrides) {
  if (runs < 1) throw std::invalid_argument("mc: runs must be at least 1, got " + std::to_string(runs));
  if (jobs < 1) throw std::invalid_argument("mc: jobs must be at least 1, got " + std::to_string(jobs));
  sim::BatchOptions o;
  o.out = out;
  o.runs = runs;
  o.jobs = jobs;
  o.force = force;
  o.resume = resume;
  o.overrides = overrides;
  if (!shard.empty()) o.shard = sim::parseShard(shard);
  sim::BatchOutcome b;
  {
    py::gil_scoped_release nogil;
    b = sim::runBatch(s, o);
  }
  return toPython(b.summary);
}

}  // namespace

PYBIND11_MODULE(_slambot, m) {
  m.doc() = "slambot's library from Python: scenarios, simulation, runs and batches (docs/python.md)";
  m.attr("__version__") = sim::versionString();

  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);

  py::class_<sim::Scenario>(m, "Scenario", "A loaded and validated scenario (load_scenario)")
      .def_readonly("name", &sim::Scenario::name)
      .def_readonly("description", &sim::Scenario::description)
      .def_readwrite("seed", &sim::Scenario::seed, "Base seed of the random streams (what --seed replaces)")
      .def_readonly("duration", &sim::Scenario::duration, "[s]")
      .def_readonly("source_path", &sim::Scenario::source_path)
      .def_readonly("canonical", &sim::Scenario::canonical, "Canonical YAML text (hashed into outputs)")
      .def_property_readonly("frame_count", &sim::Scenario::frameCount)
      .def_property_readonly("hash", [](const sim::Scenario& s) { return sim::scenarioHash(s); })
      .def_property_readonly("estimator", [](const sim::Scenario& s) {
        return std::string(sim::estimatorTypeName(s.estimator.type));
      })
      .def_property_readonly("planar", [](const sim::Scenario& s) { return s.planar.has_value(); })
      .def("__repr__", [](const sim::Scenario& s) {
        return "<slambot.Scenario '" + s.name + "' estimator=" + sim::estimatorTypeName(s.estimator.type) +
               " frames=" + std::to_string(s.frameCount()) + " seed=" + std::to_string(s.seed) + ">";
      });

  m.def("load_scenario", [](const std::string& path, const std::vector<std::string>& overrides) {
        return fromLoad(sim::loadScenarioFile(path, overrides));
      },
        py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Load and validate a scenario file; overrides are --set strings 'key.path=value'. "
        "ScenarioError (a ValueError) lists every error as FILE:LINE:COL: error: KEY: MESSAGE.");
  m.def("load_scenario_text", [](const std::string& text, const std::string& label,
                                 const std::vector<std::string>& overrides) {
        return fromLoad(sim::loadScenarioText(text, label, overrides));
      },
        py::arg("text"), py::arg("label") = "<text>.yaml", py::arg("overrides") = std::vector<std::string>{},
        "Same as load_scenario for YAML text; label names it in messages (its stem is the default name).");
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("run") = 0,
        "Simulate the scenario (camera scenarios): dict of t (n,), T_wc (n,4,4) true camera-to-world, "
        "v_w, omega_c (n,3), and measurements: flat arrays over all frames (frame, id, uv (m,2), sigma, "
        "uv_true, depth, object, moving, outlier).");
  m.def("run", &runOne, py::arg("scenario"), py::arg("run") = 0, py::arg("out") = py::none(),
        py::arg("force") = false,
        "Run the scenario's estimator and score it (what `slambot run` does); with out, also write the "
        "run folder. dict: metrics (metrics.csv's columns as arrays), T_wc_true, T_wc_est (n,4,4), t_est, "
        "P_pose (n,6,6), landmarks (the final map), summary (summary.json), diverged, estimator.");
  m.def("mc", &runBatch, py::arg("scenario"), py::arg("runs"), py::arg("out"), py::arg("jobs") = 1,
        py::arg("force") = false, py::arg("resume") = false, py::arg("shard") = "",
        py::arg("overrides") = std::vector<std::string>{},
        "Run a Monte Carlo batch into folder out (what `slambot mc` does; overrides are only recorded in "
        "batch.json: apply them when loading). Returns mc_summary.json as a dict.");
  m.def("read_metrics", [](const std::string& path) { return metricsArrays(sim::readMetricsFile(path)); },
        py::arg("path"), "A metrics.csv file as a dict of arrays, checked as `mc` reads it.");
  m.def("metrics_columns", &sim::metricsColumns, "The columns of metrics.csv, in order.");
}
