/// @file
/// One run of a scenario: the MuJoCo plant, the controller with its own stand-alone arm models,
/// simulated sensors, targets, operator disturbances, metrics, a log and renders.
///
/// Data flows one way: scenario → controller configuration → HybridController (which owns the
/// robot-side signal path) → torques → plant; the plant's ground truth goes only to the metrics,
/// the log and the renders.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "reldyn/experiment/run_log.hpp"
#include "reldyn/experiment/run_result.hpp"
#include "reldyn/experiment/scenario.hpp"

namespace reldyn::sim {

struct RunOptions {
  experiment::LogSink* log = nullptr;            ///< null: no log
  std::string render_dir;            ///< empty: no renders
  int snapshots = 6;                 ///< rendered PNG snapshots (and one strip) per run
  double video_fps = 0.0;            ///< > 0: also an MP4 at this frame rate
  std::string replay_data;           ///< the browser replay's replay_data.js (docs/replay.md); empty: none
  std::function<void(double)> progress;  ///< fraction of this run done
};

/// Runs one run; a divergence ends the run and is reported (diverged, failure), not thrown.
/// Throws reldyn::Error for bad input (unreachable initial pose, unknown link, ...).
experiment::RunResult run_scenario_run(const experiment::Scenario& scenario, const experiment::RunSpec& run, const RunOptions& options);

}  // namespace reldyn::sim
