/// @file
/// Shaving-foam markers: white irregular blobs that mark the gripping and the cleaning
/// spot on the chain (paper, Experiment 1), drawn per run from a seed within stated ranges.
///
/// A marker is a cluster of overlapping ellipsoid lumps in its anchor frame: origin on the surface
/// the foam sits on, z along the surface's outward normal, x and y in the surface (x along the
/// chain). The lumps are recentred so that their footprint centroid (lump centres weighted by
/// footprint area) is the origin: the anchor is the spot the marker marks, the ground truth
/// perception is measured against. Lumps sink `sink` of their thickness into the surface, as foam
/// spreads on what it lies on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reldyn/core/types.hpp"

namespace reldyn::experiment {

struct FoamMarkerOptions {
  int min_lumps = 3, max_lumps = 6;
  double min_lump_radius = 0.007, max_lump_radius = 0.013;  ///< m, semi-axes in the surface
  double min_lump_height = 0.006, max_lump_height = 0.012;  ///< m, semi-axis along the normal
  double spread_x = 0.012, spread_y = 0.003;  ///< m, lump centres within ± these of the spot (before recentring)
  double sink = 0.3;
};

struct FoamLump {
  Vector3 centre;     ///< anchor frame, m
  Vector3 semi_axes;  ///< m, x and y in the surface, z along the normal
  double yaw = 0.0;   ///< rad, about the normal
};

struct FoamMarker {
  std::vector<FoamLump> lumps;
};

/// Throws reldyn::Error (one line) for empty or inverted ranges.
FoamMarker random_foam_marker(const FoamMarkerOptions& options, std::uint64_t seed);

}  // namespace reldyn::experiment
