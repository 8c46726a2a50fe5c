// libFuzzer target: the scenario-file loader (reldyn::sim::load_scenario) on arbitrary bytes.
// Same contract as fuzz_setup.cpp: a Scenario or one-line reldyn::Error, nothing else escapes.
// The loader does not open the setup file, so the input alone is the whole input.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "reldyn/core/error.hpp"
#include "reldyn/sim/scenario.hpp"

namespace {

std::string g_input;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::filesystem::path dir =
      std::filesystem::path("/dev/shm") / ("reldyn-fuzz-scenario-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  g_input = (dir / "scenario.yaml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(g_input, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const reldyn::sim::Scenario s = reldyn::sim::load_scenario(g_input);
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
    const std::string m = e.what();
    if (m.empty() || m.find('\n') != std::string::npos || m.find('\r') != std::string::npos) {
      std::fprintf(stderr, "reldyn::Error message is not one non-empty line: [%s]\n", m.c_str());
      std::abort();
    }
  }
  return 0;
}
