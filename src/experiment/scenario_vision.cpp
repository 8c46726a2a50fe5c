// The scenario sections of Experiment 1 from the stand (reldyn/experiment/vision_task.hpp).
#include "scenario_vision.hpp"

#include <climits>
#include <cmath>
#include <set>

namespace reldyn::experiment {

using yaml::Reader;

namespace {

// [lo, hi] with lo <= hi.
void read_range(const Reader& r, const YAML::Node& n, const std::string& key, double& lo, double& hi) {
  const VectorX v = r.vector(n, key, 2);
  if (v(0) > v(1)) r.fail(key, "must be [lower, upper] with lower <= upper");
  lo = v(0);
  hi = v(1);
}

void read_marker_range(const Reader& r, const YAML::Node& n, const std::string& key, double length, MarkerRange& m) {
  r.keys(n, key, {"along", "across"}, {"along"});
  read_range(r, n["along"], key + ".along", m.along_min, m.along_max);
  if (m.along_min < 0.0 || m.along_max > length) r.fail(key + ".along", "must lie on the chain (0 to plant.chain.length)");
  if (n["across"]) read_range(r, n["across"], key + ".across", m.across_min, m.across_max);
}

void read_markers(const Reader& r, const YAML::Node& n, Scenario& s) {
  r.keys(n, "markers", {"grip", "clean", "foam"}, {"grip", "clean"});
  VisionTaskSpec& v = s.vision;
  read_marker_range(r, n["grip"], "markers.grip", s.plant.chain.length, v.grip);
  read_marker_range(r, n["clean"], "markers.clean", s.plant.chain.length, v.clean);
  if (v.clean.along_min <= v.grip.along_max) r.fail("markers.clean.along", "must lie beyond markers.grip.along");
  if (const YAML::Node f = n["foam"]) {
    FoamMarkerOptions& o = v.foam;
    const std::pair<const char*, double*> numbers[] = {
        {"min_lump_radius", &o.min_lump_radius}, {"max_lump_radius", &o.max_lump_radius},
        {"min_lump_height", &o.min_lump_height}, {"max_lump_height", &o.max_lump_height},
        {"spread_x", &o.spread_x}, {"spread_y", &o.spread_y}, {"sink", &o.sink}};
    std::set<std::string> allowed = {"min_lumps", "max_lumps"};
    for (const auto& [key, field] : numbers) allowed.insert(key);
    r.keys(f, "markers.foam", allowed);
    for (const auto& [key, field] : numbers)
      if (f[key]) *field = r.non_negative(f[key], std::string("markers.foam.") + key);
    if (f["min_lumps"]) o.min_lumps = r.integer(f["min_lumps"], "markers.foam.min_lumps", 1, 20);
    if (f["max_lumps"]) o.max_lumps = r.integer(f["max_lumps"], "markers.foam.max_lumps", 1, 20);
  }
}

void read_noise(const Reader& r, const YAML::Node& n, StructuredLightNoise& o) {
  const std::string key = "camera.noise";
  const std::pair<const char*, double*> numbers[] = {
      {"sigma_0", &o.sigma_0}, {"sigma_k", &o.sigma_k}, {"z_0", &o.z_0}, {"angle_k", &o.angle_k},
      {"disparity_step", &o.disparity_step}, {"correlation_px", &o.correlation_px}, {"min_range", &o.min_range},
      {"max_range", &o.max_range}, {"max_incidence_deg", &o.max_incidence_deg}, {"edge_jump", &o.edge_jump},
      {"colour_sigma", &o.colour_sigma}};
  std::set<std::string> allowed = {"enabled", "edge_band_px"};
  for (const auto& [name, field] : numbers) allowed.insert(name);
  r.keys(n, key, allowed);
  if (n["enabled"]) o.enabled = r.boolean(n["enabled"], key + ".enabled");
  for (const auto& [name, field] : numbers)
    if (n[name]) *field = r.non_negative(n[name], key + "." + name);
  if (n["edge_band_px"]) o.edge_band_px = r.integer(n["edge_band_px"], key + ".edge_band_px", 0, 50);
  try {
    check_noise(o);
  } catch (const Error& e) {
    r.fail(key, e.what());
  }
}

void read_camera(const Reader& r, const YAML::Node& n, CameraSpec& c) {
  r.keys(n, "camera", {"pose", "fovy_deg", "resolution", "rate_hz", "noise", "calibration_error"}, {"pose"});
  c.pose = r.pose(n["pose"], "camera.pose");
  if (n["fovy_deg"]) c.fovy_deg = r.positive(n["fovy_deg"], "camera.fovy_deg");
  if (c.fovy_deg >= 180.0) r.fail("camera.fovy_deg", "must be below 180");
  if (const YAML::Node res = n["resolution"]) {
    if (!res.IsSequence() || res.size() != 2) r.fail("camera.resolution", "must be [width, height] in pixels");
    c.width = r.integer(res[0], "camera.resolution[0]", 16, 1280);
    c.height = r.integer(res[1], "camera.resolution[1]", 16, 720);  // the plant's offscreen buffer is 1280 x 720
  }
  if (n["rate_hz"]) c.rate_hz = r.positive(n["rate_hz"], "camera.rate_hz");
  if (n["noise"]) read_noise(r, n["noise"], c.noise);
  if (const YAML::Node e = n["calibration_error"]) {
    r.keys(e, "camera.calibration_error", {"position_m", "rotation_deg"});
    if (e["position_m"]) c.calibration_error_m = r.non_negative(e["position_m"], "camera.calibration_error.position_m");
    if (e["rotation_deg"]) c.calibration_error_deg = r.non_negative(e["rotation_deg"], "camera.calibration_error.rotation_deg");
  }
}

void read_perception(const Reader& r, const YAML::Node& n, VisionTaskSpec& v) {
  vision::FoamSpotConfig& c = v.perception;
  const std::pair<const char*, int*> integers[] = {{"max_saturation", &c.max_saturation}, {"min_value", &c.min_value},
                                                   {"speckle_px", &c.speckle_px}};
  const std::pair<const char*, double*> numbers[] = {
      {"min_diameter", &c.min_diameter}, {"max_diameter", &c.max_diameter}, {"min_separation", &c.min_separation},
      {"max_occluded_fraction", &c.max_occluded_fraction}, {"workspace_margin", &v.workspace_margin}};
  std::set<std::string> allowed;
  for (const auto& [key, field] : integers) allowed.insert(key);
  for (const auto& [key, field] : numbers) allowed.insert(key);
  r.keys(n, "perception", allowed);
  for (const auto& [key, field] : integers)
    if (n[key]) *field = r.integer(n[key], std::string("perception.") + key, 0, 255);
  for (const auto& [key, field] : numbers)
    if (n[key]) *field = r.non_negative(n[key], std::string("perception.") + key);
  try {
    vision::check_config(c);
  } catch (const Error& e) {
    r.fail("perception", e.what());
  }
}

// The free-motion law's settings, checked against the settings table on a scratch configuration.
void read_free_motion(const Reader& r, const YAML::Node& n, int dof, VisionTaskSpec& v) {
  const std::string key = "sequence.free_motion";
  if (!n.IsMap()) r.fail(key, "must be a mapping");
  HybridControllerConfig scratch;
  for (const auto& item : n) {
    const std::string k = Reader::one_line(item.first);
    const std::string where = Reader::join(key, k);
    const auto owned = scenario_owned_settings().find(k);
    if (owned != scenario_owned_settings().end()) r.fail(where, "is set by the scenario's " + owned->second);
    const ControllerSetting* setting = find_controller_setting(k);
    if (!item.first.IsScalar() || !setting) r.fail(where, "is not a known key");
    const SettingValue value = setting_value(r, item.second, where, *setting);
    try {
      set_controller_setting(scratch, *setting, value, dof);
    } catch (const Error& e) {
      r.fail(where, e.what());
    }
    v.free_motion.emplace_back(k, value);
  }
}

void read_sequence(const Reader& r, const YAML::Node& n, int dof, VisionTaskSpec& v) {
  SequenceConfig& c = v.sequence;
  const std::pair<const char*, double*> numbers[] = {
      {"lift", &v.lift}, {"max_spot_offset", &v.max_spot_offset}, {"attach_tolerance", &v.attach_tolerance},
      {"confirm_spread", &c.confirm_spread}, {"perceive_timeout_s", &c.perceive_timeout_s}, {"clearance", &c.clearance},
      {"standoff", &c.standoff}, {"max_speed", &c.max_speed}, {"max_angular_speed", &c.max_angular_speed},
      {"descend_speed", &c.descend_speed}, {"arrive_tolerance", &c.arrive_tolerance}, {"arrive_angle", &c.arrive_angle},
      {"arrive_speed", &c.arrive_speed}, {"grip_tolerance", &c.grip_tolerance},
      {"phase_timeout_s", &c.phase_timeout_s}, {"guarded_speed", &c.guarded_speed}, {"guarded_ramp_s", &c.guarded_ramp_s},
      {"guarded_overtravel", &c.guarded_overtravel}, {"contact_threshold_N", &c.contact_threshold},
      {"contact_debounce_s", &c.contact_debounce_s}, {"stable_band_N", &c.stable_band},
      {"stable_s", &c.stable_s}, {"wiping_blend_s", &c.wiping_blend_s}};
  std::set<std::string> allowed = {"tool_axes", "confirm_frames", "free_motion"};
  for (const auto& [key, field] : numbers) allowed.insert(key);
  r.keys(n, "sequence", allowed, {"tool_axes"});
  v.tool_axes = r.axes(n["tool_axes"], "sequence.tool_axes");
  if (n["confirm_frames"]) c.confirm_frames = r.integer(n["confirm_frames"], "sequence.confirm_frames", 1, 100);
  for (const auto& [key, field] : numbers)
    if (n[key]) *field = r.positive(n[key], std::string("sequence.") + key);
  if (n["free_motion"]) read_free_motion(r, n["free_motion"], dof, v);
}

}  // namespace

void read_stand(const Reader& r, const YAML::Node& n, Scenario& s) {
  r.keys(n, "plant.stand", {"chain", "posts", "post_width"}, {"chain"});
  ChainStandOptions& st = s.plant.stand;
  st.enabled = true;
  st.chain_in_world = r.pose(n["chain"], "plant.stand.chain");
  if (n["posts"]) st.posts = r.numbers(n["posts"], "plant.stand.posts", 0.0, false);
  if (n["post_width"]) st.post_width = r.positive(n["post_width"], "plant.stand.post_width");
}

void read_vision_task(const Reader& r, const YAML::Node& root, int dof, Scenario& s) {
  if (!root["sequence"]) {
    for (const char* section : kVisionSections)
      if (root[section]) r.fail(section, "belongs to a task sequence, and there is no 'sequence'");
    if (s.plant.stand.enabled) r.fail("plant.stand", "belongs to a task sequence, and there is no 'sequence'");
    return;
  }
  if (!s.plant.chain.enabled) r.fail("plant.chain", "is missing (the task sequence grips the chain)");
  if (!s.plant.stand.enabled) r.fail("plant.stand", "is missing (the task sequence starts with the chain on its stand)");
  for (double post : s.plant.stand.posts)
    if (post > s.plant.chain.length) r.fail("plant.stand.posts", "must lie under the chain (0 to plant.chain.length)");
  for (const char* section : {"markers", "camera"})
    if (!root[section]) r.fail(section, "is missing (the task sequence needs it)");
  VisionTaskSpec& v = s.vision;
  v.enabled = true;
  if (root["seed"]) v.seed = static_cast<std::uint64_t>(r.integer(root["seed"], "seed", 0, INT_MAX));
  read_markers(r, root["markers"], s);
  read_camera(r, root["camera"], v.camera);
  if (root["perception"]) read_perception(r, root["perception"], v);
  read_sequence(r, root["sequence"], dof, v);
}

}  // namespace reldyn::experiment
