/// @file
/// A run's browser replay (docs/replay.md): its data as recorded (the plant's bodies and geoms,
/// decimated frames of the moving bodies' poses with the overlays, plots at the full rate, the
/// outcome) and the writer of `replay_data.js` (`window.RELDYN_REPLAY = {...};`). The runner
/// records a simulated run into it (RunOptions::replay_data); `reldyn replay` fills it from a
/// robot log.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "reldyn/plant/scene_geometry.hpp"

namespace reldyn::sim {

struct ReplayPanel {
  struct Series {
    std::string label, color;  ///< color "#rrggbb" or empty (the viewer's)
    bool dash = false;
    std::vector<double> y;     ///< one per ReplayData::plot_t; non-finite values written as null
  };
  std::string title, unit;
  std::vector<Series> series;
};

struct ReplayEvent {
  double t = 0.0;
  std::string text, level = "info";  ///< "info", "warn", "error"
};

struct ReplayData {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::string title, source;  ///< source "sim" or "robot"
  int status = -1;            ///< 1 ok, 0 failed, -1 unknown
  std::string status_text;
  double t_fail = kNone;
  std::vector<std::pair<std::string, std::string>> info;
  std::string label_A = "A · reference", label_B = "B · tool";
  SceneGeometry geometry;
  // Frames: N times; N × moving × 7 poses; optional overlays (empty: absent), N × 7 / 6 / 1.
  std::vector<double> frame_t, poses, desired_rel, ft, contact, operator_force;
  std::vector<double> plot_t;
  std::vector<ReplayPanel> panels;
  std::vector<ReplayEvent> events;
};

/// `window.RELDYN_REPLAY = {...};` with the precision of docs/replay.md (positions and
/// quaternions 5 decimals, forces 3, times 6, plots 5 significant digits, null for non-finite).
std::string replay_data_js(const ReplayData& data);

/// Writes replay_data_js(data) to `path` (through a temporary file renamed into place).
/// Throws reldyn::Error if it cannot.
void write_replay_data(const ReplayData& data, const std::string& path);

}  // namespace reldyn::sim
