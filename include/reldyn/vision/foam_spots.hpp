/// @file
/// Finds the two foam markers of the chain-cleaning task (paper, Experiment 1: shaving foam marks
/// one gripping and one cleaning spot on the chain) in an RGB-D frame and returns both spots in
/// the world frame.
///
/// Pipeline: foam pixels are bright and unsaturated (HSV thresholds) -> the mask is opened (drops
/// speckle) and closed (fills foam texture gaps) -> connected components -> per blob, the depth
/// pixels inside the blob (eroded by a margin, away from mixed border pixels) are back-projected
/// and the blob's visible surface point is their component-wise median (robust to edge outliers
/// and dropouts) -> world frame via the extrinsics -> with a known support surface (the chain's
/// top face), the spot under the foam's centre: the ray through the blob's silhouette centroid
/// cut at half the foam's median height, dropped onto the surface -> plausibility checks ->
/// labelling.
///
/// Labelling rule: the lab states the world direction `grip_to_clean` (from the chain's gripped
/// part towards its cleaned part; the scenario knows which end the gripper takes). The blob lower
/// along that direction is the gripping spot, the other the cleaning spot. The two must be at
/// least `min_separation` apart along it, else the labelling would be a guess.
///
/// Any blob bigger than speckle that fails a check makes the whole detection fail: the caller
/// holds the robot still rather than act on a guess.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reldyn/core/types.hpp"
#include "reldyn/vision/foam_spot_config.hpp"
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::vision {

struct FoamBlob {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  ///< of the blob's mask
  int area_px = 0;
  int bbox_x = 0, bbox_y = 0, bbox_width = 0, bbox_height = 0;  ///< px
  int valid_depth_px = 0;
  double diameter = 0.0;  ///< m, 0 without depth
  Vector3 surface_point = Vector3::Zero();  ///< world: the foam's visible surface (median)
  double height = 0.0;                      ///< m, surface_point above the support plane (if set)
  Vector3 spot = Vector3::Zero();           ///< world: the marked spot (on the support plane if set)
  std::string rejection;                    ///< empty if plausible, else why not
};

struct FoamSpots {
  std::string error;            ///< empty on success, else one line: what failed and why
  std::vector<FoamBlob> blobs;  ///< every non-speckle blob, for drawing and diagnosis
  int grip_blob = -1, clean_blob = -1;  ///< indices into blobs (success only)
  Vector3 grip = Vector3::Zero();       ///< world, m (success only)
  Vector3 clean = Vector3::Zero();

  bool ok() const { return error.empty(); }
};

/// Throws reldyn::Error for a malformed frame or config; a scene where the markers cannot be
/// found reliably is not an exception but a result with `error` set.
FoamSpots find_foam_spots(const RgbdFrame& frame, const FoamSpotConfig& config);

}  // namespace reldyn::vision
