#include "reldyn/experiment/camera_noise.hpp"

#include <cmath>
#include <string>

#include "reldyn/core/error.hpp"

namespace reldyn::experiment {

double StructuredLightNoise::sigma_z(double z, double theta) const {
  const double grazing = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
  return sigma_0 + sigma_k * (z - z_0) * (z - z_0) + angle_k / std::sqrt(z) * grazing;
}

void check_noise(const StructuredLightNoise& n) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("depth noise: ") + what);
  };
  for (double v : {n.sigma_0, n.sigma_k, n.z_0, n.angle_k, n.disparity_step, n.correlation_px, n.edge_jump, n.colour_sigma})
    need(std::isfinite(v) && v >= 0.0, "sigma_0, sigma_k, z_0, angle_k, disparity_step, correlation_px, edge_jump, colour_sigma must be finite and >= 0");
  need(n.min_range > 0.0 && n.max_range > n.min_range, "need 0 < min_range < max_range");
  need(n.max_incidence_deg > 0.0 && n.max_incidence_deg < 90.0, "max_incidence_deg must be in (0, 90)");
  need(n.edge_band_px >= 0, "edge_band_px must be >= 0");
}

}  // namespace reldyn::experiment
