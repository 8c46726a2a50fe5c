// The simulated RGB-D sensor (internal to reldyn_plant: it takes MuJoCo's model and data): a named
// MJCF camera rendered offscreen (headless EGL) into colour and metric depth, then passed through
// the structured-light noise model (reldyn/plant/rgbd_sensor.hpp).
//
// Frames: MuJoCo's camera looks along its −z with y up; the frames it returns use OpenCV's
// optical frame (x right, y down, z forward; reldyn/vision/rgbd_frame.hpp), R_world_optical =
// R_world_mujoco_camera · diag(1, −1, −1). Intrinsics: square pixels, fy = fx = (height / 2) /
// tan(fovy / 2), principal point at the image centre, cx = (width − 1) / 2, cy = (height − 1) / 2,
// as MuJoCo's renderer sets its frustum from the camera's fovy and the image's aspect ratio.
#pragma once

#include <mujoco/mujoco.h>

#include <random>

#include "reldyn/plant/rgbd_sensor.hpp"
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::sim {

class RgbdCamera {
 public:
  // Throws reldyn::Error (one line) for an unknown camera, a resolution larger than the model's
  // offscreen buffer, bad noise settings, or no headless OpenGL (EGL) on this machine.
  RgbdCamera(const mjModel* model, const RgbdCameraOptions& options);
  ~RgbdCamera();
  RgbdCamera(const RgbdCamera&) = delete;
  RgbdCamera& operator=(const RgbdCamera&) = delete;

  const vision::CameraIntrinsics& intrinsics() const { return intrinsics_; }
  // The optical frame in the world for the current state of `data` (after mj_forward / mj_step).
  Pose pose(const mjData* data) const;

  // Renders what the camera sees in `data` (after mj_forward / mj_step) into `frame` (resized),
  // noise included unless options.noise.enabled is false. Each call draws fresh noise from the
  // camera's own generator, seeded by options.seed.
  void capture(mjData* data, vision::RgbdFrame& frame);

 private:
  void read_images(vision::RgbdFrame& frame);

  const mjModel* model_;
  RgbdCameraOptions options_;
  int camera_id_ = -1;
  vision::CameraIntrinsics intrinsics_;
  std::mt19937_64 rng_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_;
  std::vector<std::uint8_t> rgb_buffer_;  // bottom row first, as OpenGL reads it
  std::vector<float> depth_buffer_;
};

}  // namespace reldyn::sim
