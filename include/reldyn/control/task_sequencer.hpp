/// @file
/// Experiment 1 as the paper ran it (issue #15): the phases from a robot at rest to the hybrid
/// force/position task, on top of HybridController. It sees what a robot sees (joint state, the
/// raw F/T reading, the perception's results) and outputs joint torques; nothing here knows a
/// simulator. The grip is a hand-shake with whoever attaches the chain: the operator in the
/// paper, a weld in the simulation. step() does not allocate.
///
///   perceive ─(confirm_frames consistent detections, a plan)→ approach ─(both arms arrived)→ grip
///   ─(A at its spot, attachment confirmed)→ lift ─(arrived)→ tool_approach ─(contact detected)→
///   contact ─(f_d ramped, force steady)→ wiping;
///   any phase ─(timeout, refused plan, no contact, abort())→ failed.
///
/// - perceive: the arms hold their start poses. It needs confirm_frames consecutive valid
///   detections, each within confirm_spread of the mean of those before it; a failed or
///   inconsistent one starts the count again. Without them by perceive_timeout_s the sequence
///   fails with the last detection's error: it never acts on a guess. Then the plan
///   (plan_chain_task) from the detections' mean; a refused plan fails too.
/// - approach: A's tip on a minimum-jerk path to `clearance` above its grip pose (along the
///   fixture's up), B's tip on one to its pre-contact pose (standoff before the contact pose along
///   the pressing direction, relative to A's lifted pose); both take the same time, the slower
///   arm's at max_speed / max_angular_speed. Arrived (the arms' own kinematics): A's tip within
///   arrive_tolerance and arrive_angle of its path's end, B's tip as close to its path's end
///   relative to A's (what B's relative task tracks), both slower than arrive_speed.
/// - grip: A descends to the grip pose at descend_speed. Within grip_tolerance and arrived it asks
///   for the attachment (grip_requested()) and holds until confirm_grip(); from then on the chain
///   is A's payload (HybridController::set_payload).
/// - lift: A lifts the chain by the fixture's lift at descend_speed; B holds its pose, which is
///   then its pre-contact pose relative to A.
/// - tool_approach (guarded move): B's relative target moves along the pressing direction at
///   guarded_speed (reached over guarded_ramp_s, minimum jerk); contact is the processed F/T
///   force along that direction (the controller's, of the cycle before) above contact_threshold
///   for contact_debounce_s (ContactDetector). No contact within standoff + guarded_overtravel fails.
/// - contact: the contact law (the controller's own configuration) takes over; the force integral
///   starts at zero and f_d at the force measured at contact, ramping to the task's wrench over
///   force_ramp_s (minimum jerk); the posture task holds the configuration at contact. Steady:
///   after the ramp, the force within stable_band of the task's for stable_s.
/// - wiping: the task's own relative motion (WipingMotion) fades in over wiping_blend_s; the
///   reference arm's absolute target may be moved (the operator of the paper's strips 3-5).
/// - failed: the arms hold the poses they had when it failed, under the free-motion law; message().
/// The free phases run the free-motion law (free_motion_config()), the contact phases the
/// controller's own. Along the free phases the null-space posture task's reference q_d moves
/// with the planned tips, q̇_d = [J_A⁺ v_A; J_B⁺ v_B] (damped least squares): it holds the arms'
/// self-motion (which the relative and absolute tasks leave free) without pulling against the
/// paths; it stands still where the targets do, and from contact on holds the configuration at contact.
#pragma once

#include <functional>

#include "reldyn/control/chain_task.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/control/minimum_jerk.hpp"

namespace reldyn {

enum class TaskPhase { perceive, approach, grip, lift, tool_approach, contact, wiping, failed };

template <>
struct EnumNames<TaskPhase> {
  static constexpr const char* what = "phase";
  static constexpr std::array<std::pair<TaskPhase, const char*>, 8> table{
      {{TaskPhase::perceive, "perceive"}, {TaskPhase::approach, "approach"}, {TaskPhase::grip, "grip"},
       {TaskPhase::lift, "lift"}, {TaskPhase::tool_approach, "tool_approach"}, {TaskPhase::contact, "contact"},
       {TaskPhase::wiping, "wiping"}, {TaskPhase::failed, "failed"}}};
};

struct SequenceConfig {
  ChainFixture chain;
  Pose base_A_in_world;                 ///< A's base {1} in the world the camera is calibrated in
  Matrix3 tool_axes = Matrix3::Identity();  ///< {3}'s orientation in {2} at contact
  Vector6 task_wrench = Vector6::Zero();    ///< the task's f_d ({2}, tool on environment); its force gives the pressing direction
  HybridControllerConfig free_motion;   ///< the law of the free phases (free_motion_config())

  int confirm_frames = 3;               ///< consecutive valid detections needed
  double confirm_spread = 0.005;        ///< m: each detected spot within this of the detections' mean
  double perceive_timeout_s = 3.0;

  double clearance = 0.08;              ///< m: A arrives this far above its grip pose, then descends
  double standoff = 0.04;               ///< m: B waits this far before the contact pose
  double max_speed = 0.15;              ///< m/s: peak tip speed of the approach paths
  double max_angular_speed = 0.5;       ///< rad/s
  double descend_speed = 0.05;          ///< m/s: peak speed of the descent and the lift
  double arrive_tolerance = 0.005;      ///< m
  double arrive_angle = 0.035;          ///< rad
  double arrive_speed = 0.01;           ///< m/s
  double grip_tolerance = 0.003;        ///< m: A's tip (own kinematics) this close to its grip pose
  double phase_timeout_s = 4.0;         ///< s a phase may last beyond its path's duration

  double guarded_speed = 0.02;          ///< m/s along the pressing direction
  double guarded_ramp_s = 0.2;          ///< s to reach it (minimum jerk)
  double guarded_overtravel = 0.03;     ///< m beyond the expected surface before giving up
  double contact_threshold = 3.0;       ///< N, processed F/T along the pressing direction
  double contact_debounce_s = 0.024;    ///< s above the threshold, every cycle
  double force_ramp_s = 1.0;            ///< s
  double stable_band = 1.0;             ///< N
  double stable_s = 0.3;                ///< s
  double wiping_blend_s = 1.0;          ///< s
};

/// The free phases' law derived from the contact law: every relative axis position-controlled;
/// each formerly force-controlled axis gets the largest K_p, K_v of the position-controlled axes
/// of its kind (translation, rotation; unchanged if there are none); no force gains (so no force
/// integral winds up before contact). Everything else (null space, absolute task, F/T path) as
/// configured; callers may change it after.
HybridControllerConfig free_motion_config(const HybridControllerConfig& contact_law);

/// Throws reldyn::Error (one line) naming the first bad setting.
void check_sequence_config(const SequenceConfig& config);

/// One perception result: both spots in the world (m), or why there are none.
struct SpotDetection {
  bool valid = false;
  Vector3 grip = Vector3::Zero(), clean = Vector3::Zero();
  const char* error = "";  ///< one line, valid for the call
};

/// Contact from the processed F/T signal: the force above `threshold` in every control cycle for
/// `debounce_s` (at least one cycle); one cycle below starts the count again, so noise spikes and
/// impacts shorter than that are not contact.
class ContactDetector {
 public:
  ContactDetector(double threshold, double debounce_s, double rate_hz);
  void reset() { count_ = 0; }
  /// One cycle's force (N, along the pressing direction); true from the cycle contact is confirmed in.
  bool update(double force);
  bool detected() const { return count_ >= needed_; }
  int cycles_needed() const { return needed_; }

 private:
  double threshold_;
  int needed_, count_ = 0;
};

/// The guarded move's travel (s, m), speed (ds) and acceleration (dds) at time t from its start:
/// the speed rises from 0 to `speed` over ramp_s as a minimum-jerk profile and stays there.
MinimumJerk guarded_travel(double t, double speed, double ramp_s);

/// The task's own relative motion during wiping, as a function of the time since wiping began:
/// an offset [position; rotation vector] of the relative target from the contact pose, in {2},
/// with its velocity and acceleration.
using WipingMotion = std::function<void(double t, Vector6& offset, Vector6& velocity, Vector6& acceleration)>;

/// The operator's motion of the reference arm's absolute target during wiping, in {1}.
struct ReferenceMotion {
  Vector3 offset = Vector3::Zero(), velocity = Vector3::Zero();
};

class TaskSequencer {
 public:
  /// `controller` runs the contact law (its configuration) and is stepped by this sequencer only.
  /// Throws reldyn::Error for bad settings.
  TaskSequencer(HybridController& controller, const SequenceConfig& config, WipingMotion wiping);

  /// Starts in `perceive` at time t (s) with the arms at rest at q; resets the controller (its
  /// F/T bias is taken at the next step, so call this with the tool in free air).
  void reset(double t, const Eigen::Ref<const VectorX>& q);
  /// One control cycle: q, dq (arm A's joints first), the sensor's raw F/T reading, this cycle's
  /// new perception result (or null) and the operator's motion of the reference (or null).
  /// Returns the joint torques.
  const VectorX& step(double t, const Eigen::Ref<const VectorX>& q, const Eigen::Ref<const VectorX>& dq,
                      const FtReading& raw_ft, const SpotDetection* detection = nullptr,
                      const ReferenceMotion* reference = nullptr);
  /// The chain is attached (after grip_requested()): A carries it as its payload from now on.
  /// Throws reldyn::Error if no attachment was asked for.
  void confirm_grip();
  /// Fails the sequence now (e.g. the operator cannot attach the chain); the arms hold still.
  void abort(const char* why);

  TaskPhase phase() const { return phase_; }
  bool wants_frames() const { return phase_ == TaskPhase::perceive; }
  bool grip_requested() const { return grip_requested_; }
  const TaskPlan& plan() const { return plan_; }          ///< valid from `approach` on
  bool spots_confirmed() const { return confirmed_; }
  const Vector3& grip_spot() const { return spots_[0]; }  ///< the confirmed detections' mean (world)
  const Vector3& clean_spot() const { return spots_[1]; }
  double contact_time() const { return contact_time_; }   ///< when contact was detected (NaN before)
  double wiping_time() const { return wiping_time_; }     ///< when wiping began (NaN before)
  /// The processed F/T force along the pressing direction (the controller's last step).
  double pressing_force() const;
  /// Why it failed, or the last transition, one line.
  const char* message() const { return message_.c_str(); }
  const RelativeTarget& relative_target() const { return relative_; }
  const AbsoluteTarget& absolute_target() const { return absolute_; }

 private:
  void enter(TaskPhase phase, double t);
  void fail(double t, const char* format, ...) __attribute__((format(printf, 3, 4)));
  void hold_here();
  bool arrived(double tolerance) const;  ///< both arms at their paths' ends, A within `tolerance`
  void fail_arrival(double t, const char* phase);
  void perceive(double t, const SpotDetection* detection);
  void plan_and_approach(double t);
  void advance(double t);
  void start_paths(double t, const Pose& A_end, const Pose& B_end, double speed);
  void set_targets(double t, const ReferenceMotion* reference);
  void move_posture();

  HybridController& controller_;
  SequenceConfig config_;
  WipingMotion wiping_;
  HybridControllerModel free_law_;
  DualArm arms_;            ///< the controller's models, for this cycle's kinematics
  DualArmData kinematics_;
  ContactDetector contact_;
  Vector3 press_;           ///< unit pressing direction in {2}

  TaskPhase phase_ = TaskPhase::perceive;
  double now_ = 0.0, phase_start_ = 0.0, contact_time_, wiping_time_, steady_since_;
  Message message_, detection_error_;
  int frames_ = 0;          ///< consecutive consistent valid detections
  Vector3 spots_[2], sums_[2];
  TaskPlan plan_;
  Pose tip_A_, tip_B_;      ///< this cycle's, in {1}
  Vector6 twist_A_, twist_B_;
  Pose hold_A_, hold_relative_;
  MinimumJerkPath path_A_, path_B_;  ///< the current motion phase's, in {1}
  Pose pre_contact_;        ///< {3} in {2}
  double contact_force_ = 0.0;
  bool confirmed_ = false, grip_requested_ = false, gripped_ = false;
  RelativeTarget relative_;
  AbsoluteTarget absolute_;
  VectorX q_, posture_, posture_rate_;  ///< this cycle's q; the posture reference and its rate
};

}  // namespace reldyn
