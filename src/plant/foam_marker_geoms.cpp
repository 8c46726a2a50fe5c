// Foam markers as MJCF geoms (reldyn/experiment/foam_marker.hpp draws their shape).
#include "foam_marker_geoms.hpp"

#include <Eigen/Geometry>
#include <cstdio>

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

std::string foam_marker_geoms(const FoamMarker& marker, const Pose& anchor, const std::string& name) {
  std::string xml;
  for (std::size_t i = 0; i < marker.lumps.size(); ++i) {
    const FoamLump& l = marker.lumps[i];
    const Vector3 p = anchor.rotation * l.centre + anchor.position;
    const Eigen::Quaterniond q(anchor.rotation * Eigen::AngleAxisd(l.yaw, Vector3::UnitZ()).toRotationMatrix());
    char b[400];
    std::snprintf(b, sizeof(b),
                  "<geom name=\"%s_%zu\" type=\"ellipsoid\" size=\"%.6g %.6g %.6g\" pos=\"%.9g %.9g %.9g\" "
                  "quat=\"%.9g %.9g %.9g %.9g\" rgba=\"0.97 0.97 0.95 1\" contype=\"0\" conaffinity=\"0\"/>\n",
                  name.c_str(), i, l.semi_axes.x(), l.semi_axes.y(), l.semi_axes.z(), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(),
                  q.z());
    xml += b;
  }
  return xml;
}

}  // namespace reldyn::sim
