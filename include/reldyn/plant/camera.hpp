/// @file
/// The plant's RGB-D camera: a named MJCF camera of the plant rendered offscreen (headless EGL)
/// into colour and metric depth, then through the structured-light noise model
/// (reldyn/plant/rgbd_sensor.hpp). MuJoCo's types stay inside reldyn_plant.
#pragma once

#include <memory>

#include "reldyn/plant/plant.hpp"
#include "reldyn/plant/rgbd_sensor.hpp"
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::sim {

class RgbdCamera;

class PlantCamera {
 public:
  /// Throws reldyn::Error (one line) for an unknown camera, a resolution larger than the model's
  /// offscreen buffer, bad noise settings, or no headless OpenGL (EGL) on this machine.
  PlantCamera(const Plant& plant, const RgbdCameraOptions& options);
  ~PlantCamera();
  PlantCamera(const PlantCamera&) = delete;
  PlantCamera& operator=(const PlantCamera&) = delete;

  const vision::CameraIntrinsics& intrinsics() const;
  /// Renders what the camera sees in the plant's current state into `frame` (resized).
  void capture(const Plant& plant, vision::RgbdFrame& frame);

 private:
  std::unique_ptr<RgbdCamera> camera_;
};

}  // namespace reldyn::sim
