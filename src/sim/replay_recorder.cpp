#include "replay_recorder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "reldyn/control/task_sequencer.hpp"
#include "reldyn/core/names.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace {

constexpr int kMaxContactEvents = 20;  // a chattering contact: the first ones, then a note

std::string format(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char s[200];
  std::snprintf(s, sizeof(s), f, a, b, c, d);
  return s;
}

void quaternion(const Matrix3& R, double* out) {
  const Eigen::Quaterniond q(R);
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

ReplayPanel::Series series(const std::string& label, const std::string& color, bool dash, long reserve) {
  ReplayPanel::Series s{label, color, dash, {}};
  s.y.reserve(static_cast<std::size_t>(reserve));
  return s;
}

}  // namespace

ReplayRecorder::ReplayRecorder(std::string path, const Plant& plant, const Scenario& s, const RunSpec& run, int force_axis)
    : path_(std::move(path)), scenario_(s), force_axis_(force_axis) {
  if (path_.empty()) return;
  // The runner's control cycles, as it counts them, and one frame per 1/50 s of them.
  const long steps = std::lround(s.duration_s / plant.timestep());
  const long decimation = std::max(1L, std::lround(1.0 / (run.rate_hz * plant.timestep())));
  const long cycles = steps / decimation + 2;
  stride_ = std::max(1, static_cast<int>(std::floor(run.rate_hz / 50.0)));
  const long frames = cycles / stride_ + 2;
  data_.geometry = scene_geometry(plant);
  moving_ = data_.geometry.moving_count;
  data_.title = s.name + " / " + run.name;
  data_.source = "sim";
  data_.label_A = "A · reference";
  data_.label_B = "B · tool";
  data_.info = {{"scenario", s.path},
                {"configuration", run.configuration},
                {"disturbance", run.disturbance},
                {"rate", format("%g Hz", run.rate_hz)},
                {"plant", s.plant.drive ? "drive train" : "ideal"}};
  poses_.assign(static_cast<std::size_t>(7 * moving_), 0.0);
  scratch_ = poses_;
  data_.frame_t.reserve(static_cast<std::size_t>(frames));
  data_.poses.reserve(static_cast<std::size_t>(frames * 7 * moving_));
  data_.desired_rel.reserve(static_cast<std::size_t>(frames * 7));
  data_.ft.reserve(static_cast<std::size_t>(frames * 6));
  data_.contact.reserve(static_cast<std::size_t>(frames));
  data_.operator_force.reserve(static_cast<std::size_t>(frames * 6));
  data_.plot_t.reserve(static_cast<std::size_t>(cycles));
  data_.events.reserve(kMaxContactEvents + 16);
  const char* axis = force_axis >= 0 ? (force_axis == 0 ? "x" : force_axis == 1 ? "y" : "z") : "";
  ReplayPanel force{force_axis >= 0 ? std::string("force along {2} ") + axis : "contact normal force", "N", {}};
  force.series.push_back(series("contact (true)", "#2a7ab0", false, cycles));
  if (force_axis >= 0) {
    force.series.push_back(series("F/T (controller)", "#c2185b", false, cycles));
    force.series.push_back(series("desired", "#333333", true, cycles));
  }
  ReplayPanel position{"relative position error (position axes of {2})", "mm", {}};
  ReplayPanel orientation{"relative orientation error", "mrad", {}};
  const char* colors[] = {"#d62728", "#2ca02c", "#1f77b4"};
  for (int i = 0; i < 3; ++i) {
    const std::string name = std::string(1, "xyz"[i]);
    if (s.position_axes(i) != 0.0) position.series.push_back(series(name, colors[i], false, cycles));  // not the force axis
    orientation.series.push_back(series(name, colors[i], false, cycles));
  }
  ReplayPanel person{"operator force", "N", {}};
  person.series.push_back(series("|F|", "#00897b", false, cycles));
  data_.panels = {force, position, orientation, person};
  if (s.plant.cabinet.enabled) {
    ReplayPanel doors{"door angles", "deg", {}};
    doors.series.push_back(series("door A", "#6f86a6", false, cycles));
    doors.series.push_back(series("door B", "#e8833a", false, cycles));
    data_.panels.push_back(doors);
  }
}

void ReplayRecorder::at(const Tick& tick, const Plant& plant, const HybridControllerData& cd, const RelativeTarget& target,
                        const Operator* person, double task_t) {
  if (path_.empty()) return;
  const double t = tick.t;
  last_t_ = t;
  // Plots: every cycle.
  data_.plot_t.push_back(t);
  std::vector<ReplayPanel::Series>& force = data_.panels[0].series;
  if (force_axis_ >= 0) {
    force[0].y.push_back(tick.f_contact_axis);
    force[1].y.push_back(tick.f_rel(force_axis_));
    force[2].y.push_back(tick.f_rel_d(force_axis_));
  } else {
    force[0].y.push_back(tick.normal_force);
  }
  for (int i = 0, k = 0; i < 3; ++i) {
    if (scenario_.position_axes(i) != 0.0) data_.panels[1].series[static_cast<std::size_t>(k++)].y.push_back(1e3 * (tick.p_rel(i) - tick.p_rel_d(i)));
    data_.panels[2].series[static_cast<std::size_t>(i)].y.push_back(1e3 * tick.rot_err(i));
  }
  Vector3 point = Vector3::Zero(), push = Vector3::Zero();
  if (person) person->force_on_robot(task_t, plant, point, push);
  data_.panels[3].series[0].y.push_back(push.norm());
  if (data_.panels.size() > 4) {
    data_.panels[4].series[0].y.push_back(tick.door_A * 180.0 / M_PI);
    data_.panels[4].series[1].y.push_back(tick.door_B * 180.0 / M_PI);
  }
  // Events.
  if (tick.contact && !contact_seen_) data_.events.push_back({t, "first contact", "info"});
  if (!tick.contact && in_contact_ && contact_losses_ <= kMaxContactEvents) {
    data_.events.push_back({t, contact_losses_ < kMaxContactEvents ? "contact lost" : "contact lost (and more: not marked)", "warn"});
    ++contact_losses_;
  }
  contact_seen_ = contact_seen_ || tick.contact;
  in_contact_ = tick.contact;
  if (tick.phase != last_phase_ && tick.phase >= 0 && data_.events.size() < data_.events.capacity()) {
    data_.events.push_back({t, std::string("phase: ") + name_of(static_cast<TaskPhase>(tick.phase)), "info"});
  }
  last_phase_ = tick.phase;
  // The newest cycle's frame; every stride-th cycle (and the last one) becomes a frame.
  if (stopped_) return;
  moving_body_poses(plant, data_.geometry, scratch_.data());
  const Vector3 ft_point = plant.sensor_pose().position;
  const Vector3 ft_force = -(plant.gripper_pose().rotation * cd.wrench_measured.head<3>());
  bool finite = ft_point.allFinite() && ft_force.allFinite() && point.allFinite() && push.allFinite() &&
                target.position.allFinite() && target.rotation.allFinite();
  for (const double v : scratch_) finite = finite && std::isfinite(v);
  if (!finite) {
    stopped_ = true;  // a diverged run's frames end at its last finite state
    return;
  }
  poses_.swap(scratch_);
  for (int i = 0; i < 3; ++i) desired_[i] = target.position(i);
  quaternion(target.rotation, desired_ + 3);
  for (int i = 0; i < 3; ++i) {
    ft_[i] = ft_point(i);
    ft_[3 + i] = ft_force(i);
    operator_[i] = point(i);
    operator_[3 + i] = push(i);
  }
  all_contact_ = all_contact_ && tick.contact;
  pending_ = true;
  pending_t_ = t;
  if (ticks_++ % stride_ == 0) push_frame();
}

void ReplayRecorder::push_frame() {
  data_.frame_t.push_back(pending_t_);
  data_.poses.insert(data_.poses.end(), poses_.begin(), poses_.end());
  data_.desired_rel.insert(data_.desired_rel.end(), desired_, desired_ + 7);
  data_.ft.insert(data_.ft.end(), ft_, ft_ + 6);
  data_.contact.push_back(all_contact_ ? 1.0 : 0.0);
  data_.operator_force.insert(data_.operator_force.end(), operator_, operator_ + 6);
  all_contact_ = true;
  pending_ = false;
}

void ReplayRecorder::finish(const RunResult& r) {
  if (path_.empty()) return;
  if (pending_) push_frame();
  bool person = false;
  for (const double f : data_.panels[3].series[0].y) person = person || f > 0;
  if (!person) data_.panels.erase(data_.panels.begin() + 3);
  if (r.diverged) {
    data_.status = 0;
    data_.t_fail = last_t_;
    data_.status_text = format("DIVERGED at %.2f s: ", last_t_) + r.failure;
  } else if (r.sequence.phase == "failed") {
    data_.status = 0;
    data_.t_fail = last_t_;
    data_.status_text = "the task sequence failed" + (r.failure.empty() ? std::string() : ": " + r.failure);
  } else {
    data_.status = 1;
    data_.status_text = force_axis_ >= 0 ? format("completed: mean force %.2f N (want %.2f), contact %.1f %%, position RMS %.1f mm",
                                                  r.force_mean, r.force_desired, 100.0 * r.contact_fraction, 1e3 * r.position_rms_error)
                                         : format("completed: contact %.1f %%, position RMS %.1f mm", 100.0 * r.contact_fraction,
                                                  1e3 * r.position_rms_error);
    if (!r.sequence.phase.empty()) data_.status_text += ", ended in phase " + r.sequence.phase;
  }
  write_replay_data(data_, path_);
}

}  // namespace reldyn::sim
