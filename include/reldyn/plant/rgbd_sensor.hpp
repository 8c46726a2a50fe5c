/// @file
/// The simulated RGB-D sensor's settings and its noise model: a structured-light camera of the
/// Kinect v1 / PrimeSense kind (the paper names no model). The renderer itself (MuJoCo,
/// src/plant/rgbd_camera.hpp, reldyn/plant/camera.hpp) produces ideal images; add_sensor_noise turns them into what such a
/// sensor delivers.
///
/// Depth noise (all values published for the Kinect v1 unless marked "ours"):
/// - Axial noise, Nguyen, Izadi & Lovell, "Modeling Kinect sensor noise for improved 3D
///   reconstruction and tracking", 3DIMPVT 2012:
///     sigma_z(z, theta) = sigma_0 + sigma_k (z - z_0)^2 + angle_k / sqrt(z) * theta^2 / (pi/2 - theta)^2
///   with sigma_0 = 1.2 mm, sigma_k = 1.9 mm/m^2, z_0 = 0.4 m, angle_k = 0.1 mm·m^0.5, theta the angle
///   between the viewing ray and the surface normal. Khoshelham & Elberink, "Accuracy and
///   resolution of Kinect depth data for indoor mapping applications", Sensors 12(2) 2012, give
///   sigma_z = 1.425e-3 z^2 (sigma_0 = 0, sigma_k = 1.425e-3, z_0 = 0): the second published point.
/// - Depth quantisation: disparity is an integer, so depth comes in steps of disparity_step z^2
///   (Khoshelham & Elberink: 2.85e-3 1/m, 7 cm at 5 m).
/// - Spatially correlated noise: disparity comes from block matching over a window of about 9x9 px,
///   so neighbouring errors are correlated. Not published as a correlation length (ours: a Gaussian
///   of correlation_px, default 2 px, tested from 0 to 4 px); the per-pixel sigma stays sigma_z.
/// - No measurement (depth 0): outside [min_range, max_range] (Kinect v1: 0.5-4 m nominal, data to
///   about 5 m), at incidence angles above max_incidence_deg (ours: 75 deg; Nguyen et al. fit up to
///   about 70-80 deg, beyond which data is sparse), and within edge_band_px of a depth
///   discontinuity (projector shadow and mixed matching windows; ours: a jump between neighbours
///   of more than edge_jump z, default 1 %, band 2 px).
/// - Colour: Gaussian noise of colour_sigma levels (8 bit) per channel.
/// Colour and depth are rendered from one viewpoint, i.e. perfectly registered; a real sensor's
/// registration error (about 1-2 px) is not modelled.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "reldyn/experiment/camera_noise.hpp"
#include "reldyn/vision/rgbd_frame.hpp"

namespace reldyn::sim {

struct RgbdCameraOptions {
  std::string camera;  ///< name of an MJCF `camera`; its fovy and the resolution set the intrinsics
  int width = 640, height = 480;  ///< at most the model's offscreen buffer (`visual/global` offwidth, offheight)
  std::vector<int> hidden_geom_groups;  ///< MuJoCo geom groups the camera does not see (collision-only geoms)
  experiment::StructuredLightNoise noise;
  std::uint64_t seed = 1;
};

/// Turns an ideal frame (exact depth, 0 where nothing was hit) into a sensor frame, in place.
void add_sensor_noise(const experiment::StructuredLightNoise& noise, std::mt19937_64& rng, vision::RgbdFrame& frame);

}  // namespace reldyn::sim
