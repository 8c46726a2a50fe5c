// Foam markers as MJCF: the plant's side of reldyn/experiment/foam_marker.hpp.
#pragma once

#include <string>

#include "reldyn/experiment/foam_marker.hpp"

namespace reldyn::sim {

using experiment::FoamMarker;

/// MJCF `geom` elements, to go inside a `body`: the marker with its anchor frame at
/// `anchor_in_body`. Visual only (contype = conaffinity = 0: foam pushes nothing), named
/// NAME_0, NAME_1, ... (NAME: `name`)
std::string foam_marker_geoms(const experiment::FoamMarker& marker, const Pose& anchor_in_body, const std::string& name);

}  // namespace reldyn::sim
