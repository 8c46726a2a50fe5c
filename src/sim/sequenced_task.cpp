#include "sequenced_task.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "reldyn/vision/figures.hpp"
#include "reldyn/plant/camera.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace {

RgbdCameraOptions camera_options(const Scenario& s, const RunSpec& run) {
  const CameraSpec& c = s.vision.camera;
  RgbdCameraOptions o;
  o.camera = s.plant.stand.camera.name;
  o.width = c.width;
  o.height = c.height;
  o.noise = c.noise;
  o.seed = run_seed(s, run) + 1;
  o.hidden_geom_groups = {2};  // the chain's collision box (scene.cpp) is not a thing a camera sees
  return o;
}

// The scenario's trajectory as the task's relative motion.
WipingMotion wiping_motion(const Trajectory& tr) {
  return [&tr](double t, Vector6& offset, Vector6& velocity, Vector6& acceleration) {
    offset.setZero();
    velocity.setZero();
    acceleration.setZero();
    offset(tr.axis) = tr.value(t);
    velocity(tr.axis) = tr.velocity(t);
    acceleration(tr.axis) = tr.acceleration(t);
  };
}

// The 2nd and 98th percentiles of a frame's measured depths: the false-colour picture's range.
std::pair<double, double> depth_range(const vision::RgbdFrame& frame) {
  std::vector<float> valid;
  std::copy_if(frame.depth.begin(), frame.depth.end(), std::back_inserter(valid), [](float z) { return z > 0.0f; });
  if (valid.size() < 2) return {0.5, 1.5};
  auto at = [&valid](double q) {
    auto it = valid.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(valid.size() - 1));
    std::nth_element(valid.begin(), it, valid.end());
    return static_cast<double>(*it);
  };
  const double near = at(0.02), far = at(0.98);
  return {near, std::max(far, near + 0.05)};
}

}  // namespace

SequencedTask::SequencedTask(const Scenario& s, const RunSpec& run, Plant& plant, HybridController& controller,
                             const Pose& base_A, const VectorX& q)
    : scenario_(s),
      camera_(std::make_unique<PlantCamera>(plant, camera_options(s, run))),
      perception_(perception_config(s)),
      sequencer_(controller, sequence_config(s, controller.model().config(), base_A, controller.dof()),
                 wiping_motion(s.trajectory)) {
  const PlantOptions& o = plant.options();
  for (int i = 0; i < 2; ++i) true_spots_[i] = marker_spot(o.stand, o.chain, i);
  attach_along_ = o.stand.markers[0].along;
  chain_rest_ = plant.chain_pose();
  truth_.chain_moved_before_grip = truth_.early_contact = 0.0;
  sequencer_.reset(plant.time(), q);
}

SequencedTask::~SequencedTask() = default;

const VectorX& SequencedTask::step(double t, const Measurement& m, Plant& plant, const ReferenceMotion* reference) {
  const bool frame_due = sequencer_.wants_frames() && t + 1e-9 >= next_frame_;
  SpotDetection detection;
  if (frame_due) detection = perceive(plant);
  const VectorX& tau = sequencer_.step(t, m.q, m.dq, m.ft, frame_due ? &detection : nullptr, reference);
  if (sequencer_.grip_requested()) grip(plant);
  return tau;
}

SpotDetection SequencedTask::perceive(Plant& plant) {
  next_frame_ += 1.0 / scenario_.vision.camera.rate_hz;  // the camera's own clock: its rate on average
  camera_->capture(plant, frame_);
  frame_.camera_in_world = scenario_.vision.camera.pose;  // perception knows the calibration, not the mounting
  spots_ = vision::find_foam_spots(frame_, perception_);
  ++frames_;
  SpotDetection d;
  d.valid = spots_.ok();
  d.grip = spots_.grip;
  d.clean = spots_.clean;
  d.error = spots_.error.c_str();
  return d;
}

// The operator attaches the chain only where the gripper really is at the gripping spot.
void SequencedTask::grip(Plant& plant) {
  const Pose chain = plant.chain_pose();
  const Vector3 under_spot = chain.position + attach_along_ * chain.rotation.col(2);
  const double offset = (plant.gripper_pose().position - under_spot).norm();
  const double tolerance = scenario_.vision.attach_tolerance;
  if (offset > tolerance) {
    char why[200];
    std::snprintf(why, sizeof(why),
                  "grip: the gripper is %.1f mm from the chain's axis under the gripping spot (the operator attaches within %.1f mm)",
                  1e3 * offset, 1e3 * tolerance);
    sequencer_.abort(why);
    return;
  }
  plant.grip_chain(sequencer_.plan().payload);  // the load data the operator enters
  sequencer_.confirm_grip();
  truth_.grip_offset = offset;
}

void SequencedTask::after_step(const Plant& plant) {
  const ToolContact contact = plant.tool_contact();
  const TaskPhase phase = sequencer_.phase();
  const double t = plant.time();
  if (phase == TaskPhase::perceive || phase == TaskPhase::approach || phase == TaskPhase::grip || phase == TaskPhase::lift)
    truth_.early_contact = std::max(truth_.early_contact, contact.normal_force);
  if (phase == TaskPhase::perceive || phase == TaskPhase::approach || phase == TaskPhase::grip)
    truth_.chain_moved_before_grip =
        std::max(truth_.chain_moved_before_grip, (plant.chain_pose().position - chain_rest_.position).norm());
  if (contact.in_contact && std::isnan(onset_time_)) {
    onset_time_ = t;
    truth_.contact_onset_peak = 0.0;
  }
  // From the first touch until steady contact (the wiping's start; or the run's end without it).
  const bool steady = phase == TaskPhase::wiping || phase == TaskPhase::failed;
  if (!std::isnan(onset_time_) && !steady) {
    truth_.contact_onset_peak = std::max(truth_.contact_onset_peak, contact.normal_force);
  }
}

void SequencedTask::finish(RunResult& result, const std::string& render_dir, const std::string& name) const {
  SequenceResult q = truth_;
  q.phase = name_of(sequencer_.phase());
  q.perception_frames = frames_;
  if (sequencer_.spots_confirmed()) {
    q.grip_error = (sequencer_.grip_spot() - true_spots_[0]).norm();
    q.clean_error = (sequencer_.clean_spot() - true_spots_[1]).norm();
  }
  q.approach_s = sequencer_.wiping_time();
  q.contact_detection_delay_s = sequencer_.contact_time() - onset_time_;
  result.sequence = q;
  if (sequencer_.phase() == TaskPhase::failed && result.failure.empty()) result.failure = sequencer_.message();
  if (render_dir.empty() || frames_ == 0) return;
  const std::filesystem::path dir(render_dir);
  vision::save_detection_image(frame_, spots_, (dir / (name + "_camera.png")).string());
  const auto [near, far] = depth_range(frame_);
  vision::save_depth_image(frame_, spots_, near, far, (dir / (name + "_depth.png")).string());
}

}  // namespace reldyn::sim
