/// @file
/// Experiment 1 as the paper ran it (issue #15), the plant's side: the chain starts free, lying
/// on a stand, marked with shaving foam at a gripping and a cleaning spot, in view of an RGB-D
/// camera; A's gripper takes it with Plant::grip_chain() (a weld: the operator's hand).
///
/// The chain's frame (its MuJoCo body): origin on the chain's axis at its gripped end, z along
/// the chain, x down (into the stand), y = z × x: the frame A's tip {2} takes when it grips the
/// chain's very end (reldyn/control/chain_task.hpp). The marked face is the top one (x = −half
/// width), the wiped face the one at y = −half width.
#pragma once

#include <string>
#include <vector>

#include "reldyn/core/types.hpp"
#include "reldyn/experiment/foam_marker.hpp"

namespace reldyn::experiment {

/// A foam marker on the chain's top face.
struct FoamMarkerPlacement {
  double along = 0.0;   ///< m along the chain from its gripped end: the marked spot
  double across = 0.0;  ///< m across the top face (+y of the chain's frame)
  FoamMarker shape;
};

/// The RGB-D camera as mounted (its true pose: the scenario's calibration plus the calibration error).
struct RgbdCameraMount {
  std::string name = "rgbd";
  Pose optical_in_world;  ///< OpenCV optical frame (x right, y down, z forward) in the world
  double fovy_deg = 43.0;
};

struct ChainStandOptions {
  bool enabled = false;                 ///< false: the chain starts in A's gripper (ChainOptions::enabled)
  Pose chain_in_world;                  ///< the chain's frame at rest (see above)
  std::vector<double> posts{0.12, 0.38};  ///< the stand's posts under the chain, m along it
  double post_width = 0.02;             ///< across the chain, m: narrower than it, so the sponge passes beside
  std::vector<FoamMarkerPlacement> markers;  ///< the gripping spot's, then the cleaning spot's
  RgbdCameraMount camera;
};

}  // namespace reldyn::experiment
