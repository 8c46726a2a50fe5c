#include "reldyn/vision/foam_spot_config.hpp"

#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::vision {

void check_config(const FoamSpotConfig& c) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("foam spot config: ") + what);
  };
  need(c.max_saturation >= 0 && c.max_saturation <= 255 && c.min_value >= 0 && c.min_value <= 255,
       "max_saturation and min_value must be in 0..255");
  need(c.open_px >= 1 && c.close_px >= 1 && c.speckle_px >= 0 && c.depth_margin_px >= 0 && c.occlusion_ring_px >= 1,
       "open_px, close_px, occlusion_ring_px must be >= 1 and speckle_px, depth_margin_px >= 0");
  need(c.occlusion_depth > 0.0 && c.max_occluded_fraction >= 0.0 && c.max_occluded_fraction <= 1.0,
       "occlusion_depth must be > 0 and max_occluded_fraction in [0, 1]");
  need(std::isfinite(c.min_diameter) && std::isfinite(c.max_diameter) && c.min_diameter > 0.0 && c.max_diameter > c.min_diameter,
       "need 0 < min_diameter < max_diameter");
  need(c.min_valid_depth_fraction > 0.0 && c.min_valid_depth_fraction <= 1.0 && c.min_valid_depth_px >= 1,
       "min_valid_depth_fraction must be in (0, 1] and min_valid_depth_px >= 1");
  need(all_finite(c.workspace_min) && all_finite(c.workspace_max) && (c.workspace_min.array() < c.workspace_max.array()).all(),
       "workspace_min must be below workspace_max on every axis");
  need(all_finite(c.grip_to_clean) && c.grip_to_clean.norm() > 1e-9, "grip_to_clean must be a finite non-zero direction");
  need(std::isfinite(c.min_separation) && c.min_separation >= 0.0, "min_separation must be >= 0");
  need(!c.support || (all_finite(c.support->point) && all_finite(c.support->normal) && c.support->normal.norm() > 1e-9),
       "support plane needs a finite point and a non-zero normal");
  need(std::isfinite(c.min_height) && std::isfinite(c.max_height) && c.max_height > c.min_height, "need min_height < max_height");
}

}  // namespace reldyn::vision
