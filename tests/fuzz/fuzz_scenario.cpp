// libFuzzer target: the scenario-file loader (reldyn::experiment::load_scenario) on arbitrary bytes.
// Same contract as fuzz_setup.cpp: a Scenario or one-line reldyn::Error, nothing else escapes.
// The loader does not open the setup file, so the input alone is the whole input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "loader_fuzzing.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/scenario.hpp"

namespace {

std::string g_input;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_input = (reldyn::fuzzing::private_folder("scenario") / "scenario.yaml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  reldyn::fuzzing::write_input(g_input, data, size);
  try {
    const reldyn::experiment::Scenario s = reldyn::experiment::load_scenario(g_input);
    // A loaded scenario must be runnable as far as its numbers go.
    if (!(s.duration_s > 0) || !std::isfinite(s.duration_s) || s.runs.empty() || !(s.plant.timestep > 0)) {
      std::fprintf(stderr, "scenario loaded with an unusable duration, timestep or no runs\n");
      std::abort();
    }
    for (const auto& run : s.runs) {
      if (!(run.rate_hz > 0) || !s.configurations.count(run.configuration) || !s.disturbances.count(run.disturbance)) {
        std::fprintf(stderr, "run '%s' loaded with a bad rate or a dangling name\n", run.name.c_str());
        std::abort();
      }
    }
  } catch (const reldyn::Error& e) {
    reldyn::fuzzing::one_line_or_abort(e.what());
  }
  return 0;
}
