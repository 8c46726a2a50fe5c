// The structured-light noise model (reldyn/plant/rgbd_sensor.hpp) on synthetic depth images, and
// the foam-marker builder: statistics against the published model, invalid pixels, seeding.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>

#include "reldyn/core/error.hpp"
#include "reldyn/experiment/foam_marker.hpp"
#include "foam_marker_geoms.hpp"
#include "reldyn/plant/rgbd_sensor.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types
namespace {

using vision::RgbdFrame;

constexpr int kW = 640, kH = 480;

// A frame whose depth at pixel (u, v) is depth(u, v); the camera sits at the world origin.
RgbdFrame synthetic_frame(const std::function<double(int, int)>& depth) {
  RgbdFrame f;
  f.intrinsics = vision::CameraIntrinsics{kW, kH, 570.0, 570.0, 319.5, 239.5};
  f.rgb.assign(3 * kW * kH, 128);
  f.depth.resize(kW * kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) f.depth[v * kW + u] = static_cast<float>(depth(u, v));
  return f;
}

RgbdFrame plane_at(double z) {
  return synthetic_frame([z](int, int) { return z; });
}

// Independent Gaussian noise only: no quantisation, no correlation.
StructuredLightNoise plain_noise() {
  StructuredLightNoise n;
  n.disparity_step = 0.0;
  n.correlation_px = 0.0;
  n.colour_sigma = 0.0;
  return n;
}

// Standard deviation of the depth error over the image's central 200 x 200 px (incidence < 10 deg).
double central_sigma(const RgbdFrame& noisy, double z) {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = kH / 2 - 100; v < kH / 2 + 100; ++v)
    for (int u = kW / 2 - 100; u < kW / 2 + 100; ++u) {
      const double e = noisy.depth[v * kW + u] - z;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  return std::sqrt(sum2 / n - (sum / n) * (sum / n));
}

TEST(DepthNoise, AxialSigmaFollowsNguyenEtAl2012) {
  const StructuredLightNoise noise = plain_noise();
  std::mt19937_64 rng(7);
  for (double z : {0.6, 1.0, 1.5, 2.5, 3.5}) {
    RgbdFrame f = plane_at(z);
    add_sensor_noise(noise, rng, f);
    const double expected = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);  // at normal incidence
    EXPECT_NEAR(central_sigma(f, z) / expected, 1.0, 0.03) << "z = " << z;
  }
}

TEST(DepthNoise, AxialSigmaGrowsWithDistanceSquaredKhoshelhamElberink2012) {
  StructuredLightNoise noise = plain_noise();
  noise.sigma_0 = 0.0;
  noise.sigma_k = 1.425e-3;
  noise.z_0 = 0.0;
  noise.angle_k = 0.0;
  std::mt19937_64 rng(8);
  for (double z : {0.6, 1.2, 2.4, 3.6}) {
    RgbdFrame f = plane_at(z);
    add_sensor_noise(noise, rng, f);
    EXPECT_NEAR(central_sigma(f, z) / (z * z), 1.425e-3, 0.03 * 1.425e-3) << "z = " << z;
  }
}

// Correlation coefficient of the depth error between pixels `lag` apart along a row.
double correlation(const RgbdFrame& noisy, double z, int lag) {
  double sab = 0.0, saa = 0.0;
  for (int v = 20; v < kH - 20; ++v)
    for (int u = 20; u + lag < kW - 20; ++u) {
      const double a = noisy.depth[v * kW + u] - z, b = noisy.depth[v * kW + u + lag] - z;
      sab += a * b;
      saa += a * a;
    }
  return sab / saa;
}

TEST(DepthNoise, NeighbouringErrorsAreCorrelatedOverCorrelationPx) {
  StructuredLightNoise noise = plain_noise();
  std::mt19937_64 rng(9);
  RgbdFrame independent = plane_at(1.5);
  add_sensor_noise(noise, rng, independent);
  EXPECT_NEAR(correlation(independent, 1.5, 1), 0.0, 0.01);
  noise.correlation_px = 2.0;  // Gaussian-filtered white noise: rho(d) = exp(-d^2 / (4 s^2))
  RgbdFrame correlated = plane_at(1.5);
  add_sensor_noise(noise, rng, correlated);
  EXPECT_NEAR(correlation(correlated, 1.5, 1), std::exp(-1.0 / 16.0), 0.02);
  EXPECT_NEAR(correlation(correlated, 1.5, 4), std::exp(-1.0), 0.04);
  EXPECT_NEAR(central_sigma(correlated, 1.5) / noise.sigma_z(1.5, 0.0), 1.0, 0.1);  // per-pixel sigma kept
}

TEST(DepthNoise, DepthComesInDisparitySteps) {
  StructuredLightNoise noise;  // defaults: quantised
  std::mt19937_64 rng(10);
  RgbdFrame f = plane_at(1.0);
  add_sensor_noise(noise, rng, f);
  int valid = 0;
  for (float z : f.depth) {
    if (z <= 0.0f) continue;
    ++valid;
    const double disparity = 1.0 / (noise.disparity_step * z);
    ASSERT_NEAR(disparity, std::round(disparity), 1e-3);
  }
  EXPECT_GT(valid, kW * kH * 9 / 10);
}

TEST(DepthNoise, NoMeasurementOutOfRangeAtDiscontinuitiesAndGrazingAngles) {
  const StructuredLightNoise noise;
  std::mt19937_64 rng(11);
  auto valid_fraction = [&](RgbdFrame f) {
    add_sensor_noise(noise, rng, f);
    return std::count_if(f.depth.begin(), f.depth.end(), [](float z) { return z > 0.0f; }) / double(kW * kH);
  };
  EXPECT_EQ(valid_fraction(plane_at(0.45)), 0.0);  // nearer than min_range
  EXPECT_EQ(valid_fraction(plane_at(4.2)), 0.0);   // beyond max_range
  EXPECT_GT(valid_fraction(plane_at(3.8)), 0.99);

  // A step from 1.0 m to 1.3 m between columns 319 and 320: no depth within edge_band_px of it.
  RgbdFrame step = synthetic_frame([](int u, int) { return u < 320 ? 1.0 : 1.3; });
  add_sensor_noise(noise, rng, step);
  for (int v = 1; v < kH - 1; ++v)
    for (int u = 1; u < kW - 1; ++u) {
      const bool in_band = u >= 319 - noise.edge_band_px && u <= 320 + noise.edge_band_px;
      ASSERT_EQ(step.depth[v * kW + u] == 0.0f, in_band) << "pixel " << u << ", " << v;
    }

  // A plane through (0, 0, 1.5) m tilted about the optical x axis: no depth where it is seen at
  // more than max_incidence_deg.
  auto tilted = [](double deg) {
    const Vector3 n(0.0, std::sin(deg * M_PI / 180.0), -std::cos(deg * M_PI / 180.0));
    return synthetic_frame([n](int u, int v) {
      const Vector3 ray((u - 319.5) / 570.0, (v - 239.5) / 570.0, 1.0);
      return n.dot(Vector3(0.0, 0.0, 1.5)) / n.dot(ray);
    });
  };
  RgbdFrame steep = tilted(80.0), moderate = tilted(60.0);
  add_sensor_noise(noise, rng, steep);
  add_sensor_noise(noise, rng, moderate);
  EXPECT_EQ(steep.depth[240 * kW + 320], 0.0f);
  EXPECT_GT(moderate.depth[240 * kW + 320], 0.0f);
}

TEST(DepthNoise, SeededRepeatableAndColourNoiseAsSet) {
  const StructuredLightNoise noise;
  RgbdFrame a = plane_at(1.2), b = plane_at(1.2), c = plane_at(1.2);
  std::mt19937_64 ra(5), rb(5), rc(6);
  add_sensor_noise(noise, ra, a);
  add_sensor_noise(noise, rb, b);
  add_sensor_noise(noise, rc, c);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.depth, c.depth);
  double sum2 = 0.0;
  for (std::uint8_t v : a.rgb) sum2 += (v - 128.0) * (v - 128.0);
  EXPECT_NEAR(std::sqrt(sum2 / a.rgb.size()), noise.colour_sigma, 0.05 * noise.colour_sigma);
}

TEST(DepthNoise, BadSettingsAreOneLineErrors) {
  StructuredLightNoise noise;
  noise.max_range = 0.3;
  try {
    check_noise(noise);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "depth noise: need 0 < min_range < max_range");
  }
  noise = StructuredLightNoise{};
  noise.sigma_k = std::nan("");
  EXPECT_THROW(check_noise(noise), Error);
}

TEST(FoamMarker, SeededWithinRangesAndCentredOnItsSpot) {
  const FoamMarkerOptions o;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const FoamMarker m = random_foam_marker(o, seed);
    ASSERT_GE(static_cast<int>(m.lumps.size()), o.min_lumps);
    ASSERT_LE(static_cast<int>(m.lumps.size()), o.max_lumps);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double area = 0.0;
    for (const FoamLump& l : m.lumps) {
      for (int i = 0; i < 2; ++i) ASSERT_TRUE(l.semi_axes(i) >= o.min_lump_radius && l.semi_axes(i) <= o.max_lump_radius);
      ASSERT_TRUE(l.semi_axes.z() >= o.min_lump_height && l.semi_axes.z() <= o.max_lump_height);
      ASSERT_NEAR(l.centre.z() - l.semi_axes.z(), -2.0 * o.sink * l.semi_axes.z(), 1e-12);  // sunk into the surface
      centre += l.semi_axes.x() * l.semi_axes.y() * l.centre.head<2>();
      area += l.semi_axes.x() * l.semi_axes.y();
    }
    EXPECT_LT((centre / area).norm(), 1e-12);
  }
  EXPECT_EQ(foam_marker_geoms(random_foam_marker(o, 3), Pose{}, "m"), foam_marker_geoms(random_foam_marker(o, 3), Pose{}, "m"));
  EXPECT_NE(foam_marker_geoms(random_foam_marker(o, 3), Pose{}, "m"), foam_marker_geoms(random_foam_marker(o, 4), Pose{}, "m"));
  FoamMarkerOptions bad;
  bad.max_lump_height = 0.001;
  try {
    random_foam_marker(bad, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "foam marker: need 0 < min_lump_height <= max_lump_height");
  }
}

}  // namespace
}  // namespace reldyn::sim
