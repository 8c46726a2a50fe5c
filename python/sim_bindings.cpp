// reldyn.run_scenario: one run of a simulation scenario (MuJoCo plant + hybrid controller), its
// metrics as `reldyn sim` writes them to metrics.json, and its log as numpy columns.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <variant>

#include "bindings.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/sim/scenario.hpp"

namespace py = pybind11;

namespace reldyn::python {

namespace {

// A run's metrics: the same list as `reldyn sim`'s metrics.json (sim::run_metrics).
py::dict metrics_dict(const sim::Scenario& s, const sim::RunResult& r) {
  py::dict d;
  for (const auto& [key, value] : sim::run_metrics(s, r)) {
    std::visit([&d, &key](const auto& v) { d[py::str(key)] = v; }, value);
  }
  return d;
}

// The runner's CSV log (a header, then numbers) as {column: (T,) array}.
py::dict read_log(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> names;
  if (std::getline(in, line)) {
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  }
  std::vector<std::vector<double>> columns(names.size());
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (auto& column : columns) {
      std::getline(row, cell, ',');
      column.push_back(std::strtod(cell.c_str(), nullptr));
    }
  }
  py::dict log;
  for (std::size_t i = 0; i < names.size(); ++i) {
    log[names[i].c_str()] = py::array_t<double>(static_cast<py::ssize_t>(columns[i].size()), columns[i].data());
  }
  return log;
}

const sim::RunSpec& find_run(const sim::Scenario& s, const std::optional<std::string>& name) {
  if (s.runs.empty()) throw Error(s.path + ": no runs");
  if (!name) return s.runs.front();
  for (const auto& r : s.runs) {
    if (r.name == *name) return r;
  }
  throw Error("--run: no run of that name in " + s.path);
}

py::tuple run_scenario(const std::string& path, const std::optional<std::string>& run,
                       const std::optional<double>& duration) {
  sim::Scenario s = sim::load_scenario(path);
  if (duration) {  // as `reldyn sim --duration`
    if (!(*duration > 0.0)) throw Error("--duration must be > 0");
    s.duration_s = *duration;
    if (s.settle_s >= s.duration_s) s.settle_s = 0.5 * s.duration_s;
  }
  const sim::RunSpec& spec = find_run(s, run);

  char log_path[] = "/tmp/reldyn_log_XXXXXX";
  const int fd = mkstemp(log_path);
  if (fd < 0) throw Error("cannot create a temporary log file");
  close(fd);
  sim::RunOptions options;
  options.log_csv = log_path;
  options.snapshots = 0;
  try {
    sim::RunResult result;
    {
      py::gil_scoped_release unlocked;  // a run takes seconds; let other Python threads go on
      result = sim::run_scenario_run(s, spec, options);
    }
    py::tuple out = py::make_tuple(metrics_dict(s, result), read_log(log_path));
    std::remove(log_path);
    return out;
  } catch (...) {
    std::remove(log_path);
    throw;
  }
}

std::vector<std::string> scenario_runs(const std::string& path) {
  std::vector<std::string> names;
  for (const auto& r : sim::load_scenario(path).runs) names.push_back(r.name);
  return names;
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def("run_scenario", &run_scenario, py::arg("scenario"), py::arg("run") = py::none(),
        py::arg("duration") = py::none(),
        R"doc(Runs one run of a simulation scenario, like `reldyn sim SCENARIO --run NAME`.

scenario: path of a scenario YAML (e.g. "scenarios/chain_cleaning.yaml"); run: the run's name
(default: the first run); duration: override the scenario's duration (s). Returns
(metrics, log): metrics is the run's entry of metrics.json (a dict: force_mean_N,
position_rms_error_m, diverged, ...); log maps every column of the run's CSV log (t, q_A1, ...,
tau_B7, p_rel_x, f_rel_y, ...) to a numpy array over time. Raises reldyn.Error.)doc");
  m.def("scenario_runs", &scenario_runs, py::arg("scenario"), "The names of a scenario's runs, in order.");
}

}  // namespace reldyn::python
