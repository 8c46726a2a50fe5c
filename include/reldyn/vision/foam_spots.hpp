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
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::vision {

struct Plane {
  Vector3 point = Vector3::Zero();
  Vector3 normal = Vector3::UnitZ();  ///< outward (the side the foam is on), any length > 0
};

struct FoamSpotConfig {
  /// Segmentation, OpenCV's HSV scale (S and V in 0..255).
  int max_saturation = 60;
  int min_value = 180;
  int open_px = 3;    ///< opening kernel (px): removes isolated bright pixels
  int close_px = 5;   ///< closing kernel (px): joins the parts of one irregular blob
  int speckle_px = 30;  ///< smaller components are noise, ignored silently

  /// Plausibility of one marker.
  double min_diameter = 0.012;  ///< m, equivalent-circle diameter of the blob at its depth
  double max_diameter = 0.08;
  int depth_margin_px = 1;                ///< blob erosion before depth sampling
  double min_valid_depth_fraction = 0.1;  ///< of the eroded blob's pixels
  int min_valid_depth_px = 8;
  /// Partial occlusion: more than max_occluded_fraction of the pixels in a ring of
  /// occlusion_ring_px around the blob are nearer than the foam by occlusion_depth.
  int occlusion_ring_px = 6;
  double occlusion_depth = 0.03;  ///< m
  double max_occluded_fraction = 0.1;
  Vector3 workspace_min = Vector3::Constant(-10.0);  ///< world box the spots must lie in, m
  Vector3 workspace_max = Vector3::Constant(10.0);

  /// Labelling (see the file comment).
  Vector3 grip_to_clean = Vector3::UnitX();  ///< world direction, any length > 0
  double min_separation = 0.05;              ///< m along grip_to_clean

  /// The surface the markers lie on (the chain's top face), in the world, e.g. from the known
  /// height of the stand the chain rests on. The foam stands 5-20 mm proud of it; with the plane
  /// set, a spot is the point on it under the foam's centre (see the file comment), and a blob's
  /// median surface must stand between min_height and max_height above it (a nearer occluder or
  /// a white object off the chain fails). Unset, a spot is the foam's visible surface point.
  std::optional<Plane> support;
  double min_height = -0.005, max_height = 0.04;  ///< m
};

/// Throws reldyn::Error (one line) naming the first bad field.
void check_config(const FoamSpotConfig& config);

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
