#include "reldyn/vision/rgbd_frame.hpp"

#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::vision {

void check_frame(const RgbdFrame& f) {
  const CameraIntrinsics& k = f.intrinsics;
  if (k.width <= 0 || k.height <= 0)
    throw Error("rgbd frame: image size " + std::to_string(k.width) + "x" + std::to_string(k.height) + " is not positive");
  for (double v : {k.fx, k.fy, k.cx, k.cy})
    if (!std::isfinite(v)) throw Error("rgbd frame: intrinsics fx, fy, cx, cy must be finite");
  if (k.fx <= 0.0 || k.fy <= 0.0) throw Error("rgbd frame: focal lengths fx, fy must be positive");
  const std::size_t pixels = static_cast<std::size_t>(k.width) * k.height;
  if (f.rgb.size() != 3 * pixels)
    throw Error("rgbd frame: colour image has " + std::to_string(f.rgb.size()) + " bytes, expected " +
                std::to_string(3 * pixels) + " (width x height x 3)");
  if (f.depth.size() != pixels)
    throw Error("rgbd frame: depth image has " + std::to_string(f.depth.size()) + " values, expected " +
                std::to_string(pixels) + " (width x height)");
  if (!all_finite(f.camera_in_world.rotation) || !all_finite(f.camera_in_world.position))
    throw Error("rgbd frame: camera pose is not finite");
}

Vector3 back_project(const CameraIntrinsics& k, double u, double v, double z) {
  return Vector3((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
}

Eigen::Vector2d project(const CameraIntrinsics& k, const Vector3& p) {
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

Vector3 camera_to_world(const Pose& camera_in_world, const Vector3& p_c) {
  return camera_in_world.rotation * p_c + camera_in_world.position;
}

}  // namespace reldyn::vision
