/// @file
/// One RGB-D frame as perception receives it, from the simulator or from a real sensor's driver.
///
/// Conventions (OpenCV's, the same as ROS's "optical" frames):
/// - Pixel (u, v): u to the right, v down, integer coordinates at pixel centres, (0, 0) the
///   top-left pixel. Images are row-major, top row first.
/// - Camera frame {c}: origin at the optical centre, x right, y down, z forward along the optical
///   axis. A point p_c = (x, y, z) projects to u = fx x / z + cx, v = fy y / z + cy.
/// - Depth: z_c in metres (distance along the optical axis, not along the ray); 0 = no measurement.
/// - Extrinsics: `camera_in_world` is {c} in the world, p_world = R p_c + t.
#pragma once

#include <cstdint>
#include <vector>

#include "reldyn/core/types.hpp"

namespace reldyn::vision {

struct CameraIntrinsics {  ///< pinhole, no distortion (rectified images)
  int width = 0, height = 0;  ///< pixels
  double fx = 0.0, fy = 0.0;  ///< focal lengths, pixels
  double cx = 0.0, cy = 0.0;  ///< principal point, pixels
};

struct RgbdFrame {
  CameraIntrinsics intrinsics;
  Pose camera_in_world;
  std::vector<std::uint8_t> rgb;  ///< width × height × 3, R G B
  std::vector<float> depth;       ///< width × height, metres, 0 = invalid

  float depth_at(int u, int v) const { return depth[static_cast<std::size_t>(v) * intrinsics.width + u]; }
};

/// Throws reldyn::Error (one line) unless the intrinsics are finite and positive and the image
/// buffers have the sizes the intrinsics state.
void check_frame(const RgbdFrame& frame);

/// The point in {c} seen at pixel (u, v) with depth z (z > 0).
Vector3 back_project(const CameraIntrinsics& k, double u, double v, double z);
/// The pixel where the point p_c (in {c}, z > 0) is seen.
Eigen::Vector2d project(const CameraIntrinsics& k, const Vector3& p_c);
Vector3 camera_to_world(const Pose& camera_in_world, const Vector3& p_c);

}  // namespace reldyn::vision
