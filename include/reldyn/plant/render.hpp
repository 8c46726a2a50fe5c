/// @file
/// Headless MuJoCo renders of a run's own plant (EGL, surfaceless Mesa): PNG snapshots, a strip
/// of them, and optionally an MP4 (ffmpeg). A machine without EGL gets one warning on stderr and
/// no images; it never fails a run. A file that cannot be written is a reldyn::Error.
#pragma once

#include <memory>
#include <string>

#include "reldyn/plant/plant.hpp"

namespace reldyn::sim {

class Renderer {
 public:
  /// Renders `plant` from its task camera ("cabinet" when the scene has one, else "front") into
  /// `dir/NAME_K.png`, `dir/NAME_strip.png` and, with video_fps > 0, `dir/NAME.mp4` (NAME: the run).
  Renderer(const Plant& plant, std::string dir, std::string name, double video_fps);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  bool ok() const;
  void snapshot();     ///< the plant as it is now, labelled with its time
  void video_frame();  ///< one frame of the MP4
  void finish();       ///< writes the strip and closes the video

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reldyn::sim
