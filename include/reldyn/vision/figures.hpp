/// @file
/// Pictures of what the robot saw, for people: PNG files (OpenCV's writer).
#pragma once

#include <string>

#include "reldyn/vision/foam_spots.hpp"
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::vision {

/// The colour image with a ring around every blob (green: gripping spot, blue: cleaning spot, red:
/// rejected, yellow: plausible but unlabelled because the detection failed), each spot's world position or the detection's error, and along the
/// bottom an enlarged (x3) inset of each blob. Throws reldyn::Error if the file cannot be written.
void save_detection_image(const RgbdFrame& frame, const FoamSpots& spots, const std::string& path);

/// Depth in false colour (turbo colour map, near = blue, far = red) between near and far (m),
/// no measurement black, with a colour bar; a ring around every blob and, along the bottom, an
/// enlarged inset of each blob on its own scale (the foam's depth +- 25 mm) that shows the foam's
/// relief, the sensor noise and the dropouts at its edges. Throws reldyn::Error if the file cannot
/// be written.
void save_depth_image(const RgbdFrame& frame, const FoamSpots& spots, double near, double far, const std::string& path);

}  // namespace reldyn::vision
