/// @file
/// The simulated RGB-D camera's noise settings (a scenario's `camera.noise`); the model that
/// applies them is the plant's (reldyn/plant/rgbd_sensor.hpp).
#pragma once

namespace reldyn::experiment {

struct StructuredLightNoise {
  bool enabled = true;
  double sigma_0 = 0.0012;  ///< m
  double sigma_k = 0.0019;  ///< m / m^2
  double z_0 = 0.4;         ///< m
  double angle_k = 0.0001;  ///< m·m^0.5
  double disparity_step = 2.85e-3;  ///< 1/m; 0 = no quantisation
  double correlation_px = 2.0;      ///< 0 = independent pixels
  double min_range = 0.5, max_range = 4.0;  ///< m
  double max_incidence_deg = 75.0;
  double edge_jump = 0.01;  ///< relative depth jump between neighbouring pixels
  int edge_band_px = 2;
  double colour_sigma = 2.0;  ///< 8-bit levels

  /// The axial standard deviation (m) at depth z (m) and incidence theta (rad).
  double sigma_z(double z, double theta) const;
};

/// Throws reldyn::Error (one line) naming the first bad field.
void check_noise(const StructuredLightNoise& noise);

}  // namespace reldyn::experiment
