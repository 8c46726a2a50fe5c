// The simulated RGB-D camera and the foam-marker perception on rendered images (issue #15,
// phase 1): intrinsics, extrinsics and depth against known geometry; each spot against ground
// truth over seeds, camera poses and noise settings; the clear errors for markers out of view,
// occluded or ambiguous. Skipped only where the machine has no headless OpenGL (EGL).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "headless_gl.hpp"
#include "reldyn/vision/figures.hpp"
#include "reldyn/vision/foam_spots.hpp"
#include "rgbd_camera.hpp"
#include "vision_scene.hpp"

namespace reldyn {
namespace {

using ::testing::HasSubstr;
using testing::LoadedScene;
using testing::VisionScene;

#define REQUIRE_GL() \
  if (!sim::headless_gl_error().empty()) GTEST_SKIP() << "skipped: " << sim::headless_gl_error()

vision::RgbdFrame capture(const LoadedScene& loaded, const experiment::StructuredLightNoise& noise, std::uint64_t seed, int width = 640,
                          int height = 480) {
  sim::RgbdCameraOptions options;
  options.camera = "rgbd";
  options.width = width;
  options.height = height;
  options.noise = noise;
  options.seed = seed;
  sim::RgbdCamera camera(loaded.model, options);
  vision::RgbdFrame frame;
  camera.capture(loaded.data, frame);
  return frame;
}

experiment::StructuredLightNoise no_noise() {
  experiment::StructuredLightNoise n;
  n.enabled = false;
  return n;
}

// The chain's top face is the support; markers must be on the bar, the gripping one towards −x.
vision::FoamSpotConfig chain_config() {
  vision::FoamSpotConfig c;
  c.support = vision::Plane{Vector3(0.0, 0.0, VisionScene::bar_top()), Vector3::UnitZ()};
  c.workspace_min = Vector3(-0.3, -0.05, 0.7);
  c.workspace_max = Vector3(0.3, 0.05, 0.9);
  c.grip_to_clean = Vector3::UnitX();
  return c;
}

// Markers drawn from the seed: the gripping one on the bar's −x half, the cleaning one on +x.
VisionScene chain_scene(std::uint64_t seed) {
  VisionScene s;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> grip_x(-0.2, -0.1), clean_x(0.0, 0.18), y(-0.003, 0.003);
  s.add_marker(grip_x(rng), y(rng), 1000 * seed + 1);
  s.add_marker(clean_x(rng), y(rng), 1000 * seed + 2);
  return s;
}

TEST(RgbdCamera, IntrinsicsExtrinsicsAndDepthMatchKnownGeometry) {
  REQUIRE_GL();
  VisionScene scene;
  scene.bar_and_table = false;  // the floor (z = 0) and two evenly white balls of 20 mm radius above it
  const Vector3 balls[2] = {Vector3(0.15, 0.05, 0.1), Vector3(-0.1, -0.08, 0.07)};
  for (const Vector3& b : balls)
    scene.extra_bodies += "<geom type=\"sphere\" size=\"0.02\" pos=\"" + testing::xyz(b) + "\" material=\"glow\"/>\n";
  scene.camera_target = Vector3::Zero();
  scene.camera_position = Vector3(0.2, -0.5, 1.0);
  scene.multisamples = 0;  // with anti-aliasing, depth is sampled up to 0.4 px off the pixel centre
  const LoadedScene loaded(scene.mjcf());
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{320, 240}}) {
    const vision::RgbdFrame f = capture(loaded, no_noise(), 1, w, h);
    EXPECT_LT((f.camera_in_world.position - scene.camera_position).norm(), 1e-6);
    // Every floor pixel back-projects onto the floor: checks fx, fy, cx, cy, the optical-frame
    // convention and the depth-buffer conversion together (a wrong one tilts or bends the plane).
    int floor_px = 0;
    double worst = 0.0;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const Vector3 p = vision::camera_to_world(f.camera_in_world, vision::back_project(f.intrinsics, u, v, f.depth_at(u, v)));
        if (f.depth_at(u, v) <= 0.0f || p.z() > 0.04) continue;  // a ball
        ++floor_px;
        worst = std::max(worst, std::abs(p.z()));
      }
    EXPECT_GT(floor_px, w * h * 9 / 10);
    EXPECT_LT(worst, 1e-4) << w << "x" << h;
    std::printf("%dx%d: %d floor pixels, worst %.3f mm off the floor\n", w, h, floor_px, 1e3 * worst);
    // Each ball's silhouette centroid is where the intrinsics and extrinsics project its centre.
    vision::FoamSpotConfig c;
    c.speckle_px = 5;
    const vision::FoamSpots spots = vision::find_foam_spots(f, c);
    ASSERT_EQ(spots.blobs.size(), 2u);
    for (const Vector3& b : balls) {
      const Pose& cam = f.camera_in_world;
      const Eigen::Vector2d expected = vision::project(f.intrinsics, cam.rotation.transpose() * (b - cam.position));
      double nearest = 1e9;
      for (const vision::FoamBlob& blob : spots.blobs) nearest = std::min(nearest, (blob.centroid_px - expected).norm());
      EXPECT_LT(nearest, 0.5) << "ball at " << b.transpose() << ", " << w << "x" << h;
    }
  }
}

TEST(RgbdCamera, BadSettingsAreOneLineErrors) {
  REQUIRE_GL();
  const LoadedScene loaded(VisionScene{}.mjcf());
  sim::RgbdCameraOptions options;
  options.camera = "kinect";
  try {
    sim::RgbdCamera camera(loaded.model, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "rgbd camera: no camera 'kinect' in the model");
  }
  options.camera = "rgbd";
  options.width = 1280;
  options.height = 960;
  try {
    sim::RgbdCamera camera(loaded.model, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "rgbd camera: resolution 1280x960 must be positive and fit the model's offscreen buffer 640x480 "
                           "(<visual><global offwidth offheight>)");
  }
}

// Without EGL (here: no EGL vendor library to be found) the camera refuses with the reason.
TEST(RgbdCamera, NoHeadlessOpenGlIsAClearError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process, before any EGL call
  const LoadedScene loaded(VisionScene{}.mjcf());
  EXPECT_EXIT(
      {
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
        sim::RgbdCameraOptions options;
        options.camera = "rgbd";
        try {
          sim::RgbdCamera camera(loaded.model, options);
        } catch (const Error& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(2);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(2), "rgbd camera: no headless OpenGL: egl[A-Za-z]+ failed");
}

// Issue #15's acceptance: each spot within 10 mm of ground truth with the noise model on, over
// seeds, camera distances 0.8-1.2 m, views 30-60 deg from the vertical, and three noise settings:
// the two published Kinect v1 models, and a pessimistic one (twice Nguyen's sigma, longer
// correlation, wider edge dropout, lower grazing limit, noisier colour). A wrong spot is never
// allowed; a refusal (a clear error) only for the pessimistic setting at 60 deg, where its edge
// dropout leaves too little depth on the foam.
TEST(FoamSpots, EachSpotWithin10mmOverSeedsPosesAndNoiseModels) {
  REQUIRE_GL();
  experiment::StructuredLightNoise nguyen, khoshelham, pessimistic;
  khoshelham.sigma_0 = 0.0;
  khoshelham.sigma_k = 1.425e-3;
  khoshelham.z_0 = 0.0;
  khoshelham.angle_k = 0.0;
  pessimistic.sigma_0 *= 2.0;
  pessimistic.sigma_k *= 2.0;
  pessimistic.correlation_px = 4.0;
  pessimistic.edge_band_px = 3;
  pessimistic.edge_jump = 0.005;
  pessimistic.max_incidence_deg = 70.0;
  pessimistic.colour_sigma = 4.0;
  const std::pair<const char*, experiment::StructuredLightNoise> models[] = {
      {"Nguyen 2012", nguyen}, {"Khoshelham 2012", khoshelham}, {"pessimistic", pessimistic}};
  const double distances[] = {0.8, 1.0, 1.2}, tilts[] = {30.0, 45.0, 60.0}, azimuths[] = {-90.0, -60.0};
  double worst[3] = {0, 0, 0}, sum[3] = {0, 0, 0};
  int spots_found[3] = {0, 0, 0}, refused[3] = {0, 0, 0};
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {  // every distance with every tilt
    const double tilt = tilts[(seed / 3) % 3];
    VisionScene scene = chain_scene(seed);
    scene.place_camera(distances[seed % 3], tilt, azimuths[seed % 2]);
    const LoadedScene loaded(scene.mjcf());
    for (int m = 0; m < 3; ++m) {
      const vision::FoamSpots spots = vision::find_foam_spots(capture(loaded, models[m].second, seed), chain_config());
      if (!spots.ok()) {
        ++refused[m];
        EXPECT_TRUE(m == 2 && tilt > 45.0) << "seed " << seed << ", " << models[m].first << ": " << spots.error;
        continue;
      }
      for (const auto& [found, truth] : {std::pair{spots.grip, scene.markers[0].spot}, std::pair{spots.clean, scene.markers[1].spot}}) {
        const double e = (found - truth).norm();
        EXPECT_LT(e, 0.010) << "seed " << seed << ", " << models[m].first;
        worst[m] = std::max(worst[m], e);
        sum[m] += e;
        ++spots_found[m];
      }
    }
  }
  for (int m = 0; m < 3; ++m)
    std::printf("spot error, %-16s mean %.1f mm, worst %.1f mm over %d spots; %d of 9 scenes refused\n", models[m].first,
                1e3 * sum[m] / std::max(1, spots_found[m]), 1e3 * worst[m], spots_found[m], refused[m]);
}

std::string error_of(const VisionScene& scene) {
  const LoadedScene loaded(scene.mjcf());
  const vision::FoamSpots spots = vision::find_foam_spots(capture(loaded, experiment::StructuredLightNoise{}, 1), chain_config());
  EXPECT_FALSE(spots.ok());
  std::printf("%s\n", spots.error.c_str());
  return spots.error;
}

// A dark capsule (a stand-in for an arm link) across the ray from the camera to `spot`, 0.3 m in
// front of it, shifted sideways by `offset` (camera x) from the ray.
std::string occluder(const VisionScene& s, const Vector3& spot, double offset) {
  const Vector3 towards_camera = (s.camera_position - spot).normalized();
  const Vector3 side = towards_camera.cross(Vector3::UnitZ()).normalized();
  const Vector3 centre = spot + 0.3 * towards_camera + offset * side;
  return "<geom type=\"capsule\" size=\"0.03 0.15\" pos=\"" + testing::xyz(centre) + "\" zaxis=\"" + testing::xyz(towards_camera.cross(side)) +
         "\" rgba=\"0.3 0.3 0.35 1\"/>\n";
}

TEST(FoamSpots, MarkerOutOfViewOccludedOrAmbiguousIsAClearError) {
  REQUIRE_GL();
  const VisionScene base = chain_scene(3);
  const Vector3 clean = base.markers[1].spot;

  VisionScene out_of_view = base;  // looking 0.5 m further along −x
  out_of_view.camera_target.x() -= 0.5;
  out_of_view.camera_position.x() -= 0.5;
  EXPECT_EQ(error_of(out_of_view), "foam markers: found 1, expected 2 (a marker is out of view or occluded)");

  VisionScene at_border = base;  // camera and target moved along the camera's x: the spot on the last column
  const Matrix3 axes = base.optical_axes();
  const Vector3 to_spot = clean - base.camera_position;
  const double fx = 240.0 / std::tan(0.5 * base.fovy_deg * M_PI / 180.0);
  const double shift = to_spot.dot(axes.col(0)) - 319.5 * to_spot.dot(axes.col(2)) / fx;
  at_border.camera_position += shift * axes.col(0);
  at_border.camera_target += shift * axes.col(0);
  EXPECT_THAT(error_of(at_border), HasSubstr("touches the image border (marker partly out of view)"));

  VisionScene hidden = base;
  hidden.extra_bodies = occluder(base, clean, 0.0);
  EXPECT_EQ(error_of(hidden), "foam markers: found 1, expected 2 (a marker is out of view or occluded)");

  VisionScene half_hidden = base;
  half_hidden.extra_bodies = occluder(base, clean, 0.03);
  EXPECT_THAT(error_of(half_hidden), HasSubstr("is partly occluded (something nearer surrounds"));

  VisionScene three = base;
  three.add_marker(0.22, 0.0, 77);
  EXPECT_EQ(error_of(three), "foam markers: found 3, expected 2 (ambiguous: another white object in view?)");

  VisionScene stray = base;  // a white ball on the table beside the chain
  stray.extra_bodies = "<geom type=\"sphere\" size=\"0.02\" pos=\"0.05 0.15 0.77\" rgba=\"1 1 1 1\"/>\n";
  EXPECT_THAT(error_of(stray), HasSubstr("outside the workspace box"));
}

// Example pictures of what the robot saw. RELDYN_VISION_FIGURES=docs/figures writes the
// documentation's copies; otherwise they go to a temporary folder.
TEST(FoamSpots, ExampleFigures) {
  REQUIRE_GL();
  const char* dir_env = std::getenv("RELDYN_VISION_FIGURES");
  const std::filesystem::path dir = dir_env ? dir_env : std::filesystem::temp_directory_path() / "reldyn_vision_figures";
  std::filesystem::create_directories(dir);
  VisionScene scene = chain_scene(3);
  scene.place_camera(1.0, 45.0, -75.0);
  const LoadedScene loaded(scene.mjcf());
  const vision::RgbdFrame frame = capture(loaded, experiment::StructuredLightNoise{}, 3);
  const vision::FoamSpots spots = vision::find_foam_spots(frame, chain_config());
  ASSERT_TRUE(spots.ok()) << spots.error;
  vision::save_detection_image(frame, spots, (dir / "vision_detections.png").string());
  vision::save_depth_image(frame, spots, 0.8, 1.4, (dir / "vision_depth.png").string());
  scene.extra_bodies = occluder(scene, scene.markers[1].spot, 0.03);
  const LoadedScene occluded(scene.mjcf());
  const vision::RgbdFrame blocked = capture(occluded, experiment::StructuredLightNoise{}, 3);
  vision::save_detection_image(blocked, vision::find_foam_spots(blocked, chain_config()), (dir / "vision_occluded.png").string());
  for (const char* name : {"vision_detections.png", "vision_depth.png", "vision_occluded.png"})
    EXPECT_GT(std::filesystem::file_size(dir / name), 10000u) << name;
  std::printf("figures in %s\n", dir.c_str());
}

}  // namespace
}  // namespace reldyn
