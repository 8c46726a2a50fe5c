#include "reldyn/plant/scene_geometry.hpp"

#include <algorithm>
#include <cfloat>

#include "plant_impl.hpp"
#include "reldyn/urdf/combined_urdf.hpp"

namespace reldyn::sim {

namespace {

const char* type_name(int type) {
  switch (type) {
    case mjGEOM_PLANE: return "plane";
    case mjGEOM_SPHERE: return "sphere";
    case mjGEOM_CAPSULE: return "capsule";
    case mjGEOM_ELLIPSOID: return "ellipsoid";
    case mjGEOM_CYLINDER: return "cylinder";
    case mjGEOM_BOX: return "box";
    default: return nullptr;
  }
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// What the renders show: geom groups 0 and 1 (render.cpp hides 2, MuJoCo's default hides 3-5),
// and nothing fully transparent.
bool visible(const mjModel* m, int g) { return m->geom_group[g] >= 0 && m->geom_group[g] <= 1 && m->geom_rgba[4 * g + 3] > 0; }

// A mesh as its bounding box in the geom frame (MuJoCo stores the vertices in that frame).
void mesh_box(const mjModel* m, int g, SceneGeom& out) {
  const int mesh = m->geom_dataid[g];
  float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
  for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
    const float* x = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], x[i]);
      hi[i] = std::max(hi[i], x[i]);
    }
  }
  mjtNum centre[3], offset[3];
  for (int i = 0; i < 3; ++i) {
    centre[i] = 0.5 * (lo[i] + hi[i]);
    out.size[i] = 0.5 * (hi[i] - lo[i]);
  }
  mju_rotVecQuat(offset, centre, m->geom_quat + 4 * g);
  for (int i = 0; i < 3; ++i) out.pos[i] += offset[i];
  out.type = "box";
}

SceneTip tip(const mjModel* m, int site) {
  SceneTip t;
  t.body = m->site_bodyid[site];
  for (int i = 0; i < 3; ++i) t.pos[i] = m->site_pos[3 * site + i];
  for (int i = 0; i < 4; ++i) t.quat[i] = m->site_quat[4 * site + i];
  return t;
}

void pose_of(const mjData* d, int b, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = d->xpos[3 * b + i];
  for (int i = 0; i < 4; ++i) out[3 + i] = d->xquat[4 * b + i];
}

}  // namespace

SceneGeometry scene_geometry(const Plant& plant) {
  const Plant::Impl& p = PlantAccess::of(plant);
  const mjModel* m = p.model;
  SceneGeometry out;
  out.bodies.resize(static_cast<std::size_t>(m->nbody));
  for (int b = 0; b < m->nbody; ++b) {
    SceneBody& body = out.bodies[static_cast<std::size_t>(b)];
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    body.name = name ? name : (b == 0 ? "world" : "body_" + std::to_string(b));
    body.id = b;
    body.arm = starts_with(body.name, kCombinedPrefixA) ? 'A' : starts_with(body.name, kCombinedPrefixB) ? 'B' : 0;
    body.moving = b != 0 && m->body_weldid[b] != 0;
    if (!body.moving) pose_of(p.data, b, body.pose.data());
    if (body.moving) ++out.moving_count;
  }
  for (int g = 0; g < m->ngeom; ++g) {
    if (!visible(m, g)) continue;
    const bool mesh = m->geom_type[g] == mjGEOM_MESH && m->geom_dataid[g] >= 0;
    const char* type = mesh ? "box" : type_name(m->geom_type[g]);
    if (!type) continue;  // height fields and the like: not in reldyn's scenes
    SceneGeom geom;
    geom.type = type;
    for (int i = 0; i < 3; ++i) {
      geom.size[i] = m->geom_size[3 * g + i];
      geom.pos[i] = m->geom_pos[3 * g + i];
    }
    for (int i = 0; i < 4; ++i) geom.quat[i] = m->geom_quat[4 * g + i];
    const int material = m->geom_matid[g];
    const float* rgba = m->geom_rgba + 4 * g;
    // MuJoCo draws a material's colour where the geom keeps the default grey.
    if (material >= 0 && rgba[0] == 0.5f && rgba[1] == 0.5f && rgba[2] == 0.5f && rgba[3] == 1.0f) rgba = m->mat_rgba + 4 * material;
    for (int i = 0; i < 4; ++i) geom.rgba[i] = rgba[i];
    if (mesh) mesh_box(m, g, geom);
    geom.tool = g == p.sponge_geom;
    // A URDF link's visual and collision geoms coincide: draw one.
    std::vector<SceneGeom>& geoms = out.bodies[static_cast<std::size_t>(m->geom_bodyid[g])].geoms;
    const auto same = [&geom](const SceneGeom& o) {
      return o.type == geom.type && o.size == geom.size && o.pos == geom.pos && o.quat == geom.quat && o.tool == geom.tool;
    };
    if (std::none_of(geoms.begin(), geoms.end(), same)) geoms.push_back(geom);
  }
  out.tip_A = tip(m, p.site_gripper);
  out.tip_B = tip(m, p.site_tool);
  return out;
}

void moving_body_poses(const Plant& plant, const SceneGeometry& geometry, double* out) {
  const mjData* d = PlantAccess::of(plant).data;
  for (const SceneBody& body : geometry.bodies) {
    if (!body.moving) continue;
    pose_of(d, body.id, out);
    out += 7;
  }
}

}  // namespace reldyn::sim
