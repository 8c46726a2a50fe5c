/// @file
/// Whether a run met its scenario's targets (`targets:`, docs/scenario-files.md) and whether it
/// was expected to (`expected: fail` on its configuration or run): metrics.json's `targets_met`,
/// `targets_missed` and `expected`, and the printed summary's verdict.
#pragma once

#include <string>
#include <vector>

#include "reldyn/experiment/run_result.hpp"

namespace reldyn::experiment {

/// The run's `expected: fail` (its own, else its configuration's).
bool expected_to_fail(const Scenario& scenario, const RunSpec& run);

/// Every target the run missed, one line each ("force RMS error 0.74 N > 0.50 N"); empty: it
/// met them all. A run that diverged or was unstable misses them (the first line says so); a
/// target whose metric has no value (e.g. a task sequence that never reached steady contact) is
/// missed.
std::vector<std::string> missed_targets(const Scenario& scenario, const RunResult& result);

}  // namespace reldyn::experiment
