/// @file
/// The foam-marker perception's settings (reldyn/vision/foam_spots.hpp describes the pipeline
/// they tune): plain data and its check, no OpenCV, so that a scenario file can be read and
/// checked where the perception itself is not linked.
#pragma once

#include <optional>

#include "reldyn/core/types.hpp"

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

}  // namespace reldyn::vision
