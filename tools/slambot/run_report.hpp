#pragma once
// The lines `slambot run` and `slambot replay` print about a run: scenario, frames, NEES, NIS,
// errors, the final map, the front end and the timing.

#include <nlohmann/json.hpp>

#include "sim/estimation_run.hpp"

namespace cli {

/// Print the run's figures (j: its runSummary) to stdout.
void printRunReport(const sim::Scenario& s, const sim::RunResult& r, const nlohmann::json& j);

/// Print the `first` and `final` views of a classification summary (the "classification"
/// object of summary.json or mc_summary.json: sim::classificationJson per view), one line
/// each: precision, recall, false-alarm rate with its exact 95% interval against alpha, and
/// the undecided share. `runs` > 0 adds "pooled over N runs" (mc).
void printClassification(const nlohmann::json& cls, int runs = 0);

/// The exit status of a finished run: kExitNoResult (3) when it diverged and
/// `fail_on_diverged`, or diverged or failed the innovation health check and
/// `fail_on_inconsistent`, with the reason on stderr; kExitOk otherwise (a diverged run is a
/// result, as in mc).
int runExitCode(const sim::RunResult& r, bool fail_on_diverged, bool fail_on_inconsistent, const char* verb);

}  // namespace cli
