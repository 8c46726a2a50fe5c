// Experiment 1 from the stand (issue #15): the stand's posts, the free chain lying on them with
// its foam markers, the weld A's gripper takes it with, and the RGB-D camera.
#include <Eigen/Geometry>

#include "reldyn/core/error.hpp"
#include "scene.hpp"
#include "foam_marker_geoms.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

using mjcf::add;
using mjcf::fmt;
using mjcf::XMLElement;

namespace {

std::string quaternion(const Matrix3& r) {
  const Eigen::Quaterniond q(r);
  return fmt(q.w()) + " " + fmt(q.x()) + " " + fmt(q.y()) + " " + fmt(q.z());
}

// A marker's anchor in the chain's frame: on the top face (x = −half width), its x along the
// chain (z), its z out of the face (−x).
Pose marker_anchor(const FoamMarkerPlacement& m, double half_width) {
  Pose anchor;
  anchor.rotation << Vector3::UnitZ(), Vector3::UnitY(), -Vector3::UnitX();
  anchor.position = Vector3(-half_width, m.across, m.along);
  return anchor;
}

}  // namespace

void add_chain_on_stand(const DualArmSetup& setup, const PlantOptions& o, Scene& s) {
  const ChainOptions& c = o.chain;
  const ChainStandOptions& st = o.stand;
  if (st.markers.size() != 2) throw Error("plant: the chain on its stand needs two foam markers (gripping, cleaning)");
  XMLElement* chain = add(s.doc, s.world, "body", {{"name", "chain"}, {"pos", fmt(st.chain_in_world.position)},
                                                   {"quat", quaternion(st.chain_in_world.rotation)}});
  add(s.doc, chain, "freejoint", {{"name", "chain_free"}});
  XMLElement* box = add_bar(o, Vector3(0.0, 0.0, 0.5 * c.length), chain, s);
  box->SetAttribute("contype", 2);  // rests on the stand (conaffinity 2); still touched by the sponge (contype 1)
  for (std::size_t i = 0; i < st.markers.size(); ++i) {
    const std::string xml = foam_marker_geoms(st.markers[i].shape, marker_anchor(st.markers[i], c.half_width),
                                              i == 0 ? "foam_grip" : "foam_clean");
    tinyxml2::XMLDocument geoms;
    geoms.Parse(xml.c_str());
    for (const XMLElement* g = geoms.FirstChildElement("geom"); g; g = g->NextSiblingElement("geom"))
      chain->InsertEndChild(g->DeepClone(&s.doc));
  }
  // Posts from the chain's underside (x = +half width in its frame) down its x to the floor, dark grey.
  for (std::size_t i = 0; i < st.posts.size(); ++i) {
    const Pose& frame = st.chain_in_world;
    const double height = (frame.position + frame.rotation * Vector3(c.half_width, 0.0, st.posts[i])).z();
    const Vector3 centre = frame.position + frame.rotation * Vector3(c.half_width + 0.5 * height, 0.0, st.posts[i]);
    XMLElement* post = add(s.doc, s.world, "geom", {{"name", "stand_post_" + std::to_string(i)}, {"type", "box"},
                                                    {"pos", fmt(centre)}, {"quat", quaternion(st.chain_in_world.rotation)},
                                                    {"size", fmt(Vector3(0.5 * height, 0.5 * st.post_width, 0.02))},
                                                    {"rgba", "0.25 0.25 0.28 1"}});
    post->SetAttribute("contype", 0);
    post->SetAttribute("conaffinity", 2);
  }
  add(s.doc, mjcf::child(s.doc, s.root, "equality"), "weld",
      {{"name", "grip"}, {"body1", kCombinedPrefixA + setup.arm_A.tip_link}, {"body2", "chain"}, {"active", "false"},
       {"solref", "0.02 1"}});
}

void add_rgbd_camera(const RgbdCameraMount& camera, Scene& s) {
  // MuJoCo's camera: x right, y up, looking along −z; the optical frame: x right, y down, z forward.
  const Matrix3& r = camera.optical_in_world.rotation;
  add(s.doc, s.world, "camera", {{"name", camera.name}, {"pos", fmt(camera.optical_in_world.position)},
                                 {"xyaxes", fmt(Vector3(r.col(0))) + " " + fmt(Vector3(-r.col(1)))},
                                 {"fovy", fmt(camera.fovy_deg)}});
}

}  // namespace reldyn::sim
