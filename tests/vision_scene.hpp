// The perception tests' own small MuJoCo world: a table, a grey bar like the chain (0.5 m long,
// 30 mm square section) lying on it along world x, foam markers on the bar's top face, a camera
// about 1 m away looking down at it at about 45 deg, lights. Loaded from a string (MuJoCo VFS).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "reldyn/core/error.hpp"
#include "reldyn/experiment/foam_marker.hpp"
#include "foam_marker_geoms.hpp"

namespace reldyn::testing {

inline std::string xyz(const Vector3& v) {
  return std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z());
}

struct VisionScene {
  static constexpr double kTableTop = 0.75, kBarHalfWidth = 0.015, kBarLength = 0.5;
  Vector3 camera_position = Vector3(0.1, -0.7, 1.5);
  Vector3 camera_target = Vector3(0.0, 0.0, kTableTop + 2 * kBarHalfWidth);
  double fovy_deg = 43.0;  // Kinect v1: 57 x 43 deg at 640 x 480
  struct Marker {
    Vector3 spot;  // world, on the bar's top face
    experiment::FoamMarker shape;
  };
  std::vector<Marker> markers;
  std::string extra_bodies;  // more MJCF inside <worldbody> (occluders, test planes)
  bool bar_and_table = true;
  int multisamples = 4;  // MuJoCo's default anti-aliasing

  static double bar_top() { return kTableTop + 2 * kBarHalfWidth; }

  // The camera `distance` from the target, `tilt_deg` from the vertical, at `azimuth_deg` about
  // world z (-90: on the -y side, looking along +y).
  void place_camera(double distance, double tilt_deg, double azimuth_deg) {
    const double t = tilt_deg * M_PI / 180.0, a = azimuth_deg * M_PI / 180.0;
    camera_position = camera_target + distance * Vector3(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
  }

  // A marker on the bar's top face at x along the bar, y across it.
  void add_marker(double x, double y, std::uint64_t seed) {
    markers.push_back({Vector3(x, y, bar_top()), experiment::random_foam_marker(experiment::FoamMarkerOptions{}, seed)});
  }

  // The camera's optical frame axes (x right, y down, z forward) as columns, for a camera at
  // `camera_position` looking at `camera_target` with world z up.
  Matrix3 optical_axes() const {
    const Vector3 forward = (camera_target - camera_position).normalized();
    const Vector3 right = forward.cross(Vector3::UnitZ()).normalized();
    Matrix3 r;
    r << right, forward.cross(right), forward;
    return r;
  }

  // The same as MuJoCo's camera xyaxes: x right, y up (MuJoCo looks along its −z).
  std::string xyaxes() const {
    const Matrix3 r = optical_axes();
    return xyz(r.col(0)) + " " + xyz(-r.col(1));
  }

  // A 1024 px shadow map: MuJoCo's default 4096 makes each camera take 0.4 s to set up on
  // Mesa's CPU renderer. Material "glow" is evenly white (lighting cannot shade it), for
  // geometry tests where a ball's silhouette must be its outline, not its lit side.
  std::string mjcf() const {
    std::string xml = "<mujoco model=\"vision_test\"><visual><global offwidth=\"640\" offheight=\"480\"/><quality shadowsize=\"1024\" offsamples=\"" + std::to_string(multisamples) + "\"/></visual>\n"
                      "<asset><material name=\"glow\" emission=\"1\" specular=\"0\"/></asset><worldbody>\n"
                      "<light directional=\"true\" pos=\"0 0 3\" dir=\"0.2 0.3 -1\" diffuse=\"0.6 0.6 0.6\"/>\n"
                      "<geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" rgba=\"0.35 0.4 0.45 1\"/>\n";
    xml += "<camera name=\"rgbd\" pos=\"" + xyz(camera_position) + "\" xyaxes=\"" + xyaxes() + "\" fovy=\"" + std::to_string(fovy_deg) + "\"/>\n";
    if (bar_and_table) {
      xml += "<geom name=\"table\" type=\"box\" size=\"0.6 0.4 0.02\" pos=\"0 0 " + std::to_string(kTableTop - 0.02) +
             "\" rgba=\"0.55 0.35 0.2 1\"/>\n";
      xml += "<body name=\"chain\" pos=\"0 0 " + std::to_string(kTableTop + kBarHalfWidth) + "\">\n";
      xml += "<geom name=\"bar\" type=\"box\" size=\"" + std::to_string(0.5 * kBarLength) + " " + std::to_string(kBarHalfWidth) + " " +
             std::to_string(kBarHalfWidth) + "\" rgba=\"0.55 0.55 0.58 1\"/>\n";
      for (std::size_t i = 0; i < markers.size(); ++i) {
        Pose anchor;  // in the chain body: the bar's centre is the body origin
        anchor.position = markers[i].spot - Vector3(0.0, 0.0, kTableTop + kBarHalfWidth);
        xml += sim::foam_marker_geoms(markers[i].shape, anchor, "foam" + std::to_string(i));
      }
      xml += "</body>\n";
    }
    return xml + extra_bodies + "</worldbody></mujoco>\n";
  }
};

// A model and its data loaded from MJCF text.
struct LoadedScene {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  explicit LoadedScene(const std::string& mjcf) {
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(mjcf.size()));
    std::copy(mjcf.begin(), mjcf.end(), static_cast<char*>(vfs->filedata[vfs->nfile - 1]));
    char error[1000] = "";
    model = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
    mj_deleteVFS(vfs.get());
    if (!model) throw Error(std::string("test scene: ") + error);
    data = mj_makeData(model);
    mj_forward(model, data);
  }
  ~LoadedScene() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  LoadedScene(const LoadedScene&) = delete;
  LoadedScene& operator=(const LoadedScene&) = delete;
};

}  // namespace reldyn::testing
