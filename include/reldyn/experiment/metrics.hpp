/// @file
/// A run's metrics, one table: metrics.json's run objects, sweep.json's cases, the printed
/// summaries and the Python module's result dicts are all written from it.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "reldyn/experiment/run_result.hpp"

namespace reldyn::experiment {

/// A number (NaN: no value, JSON null, Python None), a flag, a name, a group of named numbers (the
/// plant's scales, a sequenced run's perception: a JSON object, a Python dict), or a list of lines
/// (the targets missed).
using MetricValue = std::variant<double, bool, std::string, std::map<std::string, double>, std::vector<std::string>>;

/// One metric: its key, its value for a run, and (for the printed summary) a column.
struct Metric {
  std::string key;
  MetricValue (*value)(const Scenario&, const RunResult&);
  const char* column = nullptr;  ///< summary column header; null: not printed
  const char* format = nullptr;  ///< printf format of the column
  double scale = 1.0;            ///< printed value = scale × value
};

/// Every metric, in metrics.json order.
const std::vector<Metric>& run_metric_table();

/// One run's metrics as (key, value) pairs.
std::vector<std::pair<std::string, MetricValue>> run_metrics(const Scenario& scenario, const RunResult& result);

/// The printed summary: a header line and one line per run (name first, then the columns, the
/// verdict on the targets, and why: divergence, instability, the targets missed). A number
/// without a value prints as "-".
std::string summary_header(int name_width);
std::string summary_row(const Scenario& scenario, const RunResult& result, int name_width);
/// The same row from a run's metrics as run_metrics() lists them (e.g. read back from a record).
std::string summary_row(const std::vector<std::pair<std::string, MetricValue>>& metrics, int name_width);
/// What the columns and the verdicts mean (lines to print under the table).
std::string summary_legend();
/// "N runs: A meet their targets, B miss them as expected (expected: fail), C miss them ...".
std::string summary_totals(const Scenario& scenario, const std::vector<RunResult>& results);

}  // namespace reldyn::experiment
