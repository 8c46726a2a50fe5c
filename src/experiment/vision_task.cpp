// Experiment 1 from the stand: a scenario's vision task realised for one run.
#include "reldyn/experiment/vision_task.hpp"

#include <Eigen/Geometry>
#include <random>

#include "reldyn/experiment/scenario.hpp"

namespace reldyn::experiment {

namespace {

Vector3 random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Vector3 v(gauss(rng), gauss(rng), gauss(rng));
  return v.normalized();
}

FoamMarkerPlacement place(const MarkerRange& range, const FoamMarkerOptions& foam, std::mt19937_64& rng) {
  auto uniform = [&rng](double lo, double hi) { return lo == hi ? lo : std::uniform_real_distribution<double>(lo, hi)(rng); };
  FoamMarkerPlacement m;
  m.along = uniform(range.along_min, range.along_max);
  m.across = uniform(range.across_min, range.across_max);
  m.shape = random_foam_marker(foam, rng());
  return m;
}

}  // namespace

std::uint64_t run_seed(const Scenario& s, const RunSpec& run) {
  std::uint64_t hash = 1469598103934665603ULL;  // FNV-1a of the run's name
  for (const char c : run.name) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return hash ^ (s.vision.seed * 0x9E3779B97F4A7C15ULL);
}

PlantOptions vision_plant_options(const Scenario& s, const RunSpec& run) {
  const VisionTaskSpec& v = s.vision;
  PlantOptions o = s.plant;
  std::mt19937_64 rng(run_seed(s, run));
  o.stand.markers = {place(v.grip, v.foam, rng), place(v.clean, v.foam, rng)};
  // The camera as mounted: the calibration's pose, off by the calibration error.
  const Vector3 shift = v.camera.calibration_error_m * random_direction(rng);
  const Matrix3 turn = Eigen::AngleAxisd(v.camera.calibration_error_deg * M_PI / 180.0, random_direction(rng)).toRotationMatrix();
  o.stand.camera.optical_in_world.position = v.camera.pose.position + shift;
  o.stand.camera.optical_in_world.rotation = turn * v.camera.pose.rotation;
  o.stand.camera.fovy_deg = v.camera.fovy_deg;
  return o;
}

ChainFixture chain_fixture(const Scenario& s) {
  const Pose& chain = s.plant.stand.chain_in_world;
  ChainFixture f;
  f.gripped_end = chain.position;
  f.axis = chain.rotation.col(2);
  f.up = -chain.rotation.col(0);
  f.length = s.plant.chain.length;
  f.half_width = s.plant.chain.half_width;
  ChainOptions at_end = s.plant.chain;  // the load when gripped at its very end: z_start = 0
  at_end.z_start = 0.0;
  if (s.payload_known) f.load = at_end.load();
  f.max_spot_offset = s.vision.max_spot_offset;
  f.lift = s.vision.lift;
  return f;
}

vision::FoamSpotConfig perception_config(const Scenario& s) {
  const ChainFixture f = chain_fixture(s);
  const Vector3 across = s.plant.stand.chain_in_world.rotation.col(1);
  vision::FoamSpotConfig c = s.vision.perception;
  const Vector3 top_centre = f.gripped_end + f.half_width * f.up;
  c.support = vision::Plane{top_centre, f.up};
  c.grip_to_clean = f.axis;
  // The workspace: a box around the chain's top face.
  Vector3 lo = Vector3::Constant(INFINITY), hi = -lo;
  for (double along : {0.0, f.length})
    for (double side : {-1.0, 1.0}) {
      const Vector3 corner = top_centre + along * f.axis + side * f.half_width * across;
      lo = lo.cwiseMin(corner);
      hi = hi.cwiseMax(corner);
    }
  c.workspace_min = lo - Vector3::Constant(s.vision.workspace_margin);
  c.workspace_max = hi + Vector3::Constant(s.vision.workspace_margin);
  return c;
}

SequenceConfig sequence_config(const Scenario& s, const HybridControllerConfig& contact_law, const Pose& base_A_in_world,
                               int dof) {
  SequenceConfig c = s.vision.sequence;
  c.chain = chain_fixture(s);
  c.base_A_in_world = base_A_in_world;
  c.tool_axes = s.vision.tool_axes;
  c.task_wrench = s.wrench;
  c.force_ramp_s = s.force_ramp_s;  // from the force at contact
  c.free_motion = free_motion_config(contact_law);
  for (const auto& [key, value] : s.vision.free_motion) set_controller_setting(c.free_motion, *find_controller_setting(key), value, dof);
  return c;
}

Vector3 marker_spot(const ChainStandOptions& stand, const ChainOptions& chain, int marker) {
  const FoamMarkerPlacement& m = stand.markers.at(static_cast<std::size_t>(marker));
  const Pose& c = stand.chain_in_world;
  return c.position + c.rotation * Vector3(-chain.half_width, m.across, m.along);
}

}  // namespace reldyn::experiment
