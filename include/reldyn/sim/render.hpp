// Headless MuJoCo renders (EGL, surfaceless Mesa): snapshots of a run as PNG, optional MP4.
#pragma once

#include <string>

#include "reldyn/sim/scenario.hpp"

namespace reldyn::sim {

// Writes DIR/<run>_<k>.png for every kept snapshot (and the strip DIR/<run>_strip.png), and
// DIR/<run>.mp4 from the kept frames when video is set. Rendering failures (no EGL) are reported
// on stderr and skipped; they never fail a run.
void render_snapshots(const Scenario& scenario, const RunResult& run, const std::string& dir, bool video);

}  // namespace reldyn::sim
