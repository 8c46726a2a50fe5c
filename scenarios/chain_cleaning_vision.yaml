# Experiment 1 as the paper ran it (section 5.4, Fig. 1 and Fig. 3 strips 2-5; issue #15): the
# chain lies free on a stand with shaving foam at a gripping and a cleaning spot; a calibrated
# RGB-D camera finds both; A's gripper approaches and takes the chain (the operator attaches it),
# lifts it, B's sponge approaches in a guarded move, makes contact, and the hybrid task of
# scenarios/chain_cleaning.yaml runs with its disturbances (docs/vision.md, docs/control.md).
# On the drive-train plant (the LWR's elastic joints, friction and the KRC).
scenario: chain_cleaning_vision
setup: ../models/dual_lwr4.yaml
seed: 1                 # with each run's name: the markers' places and shapes, the noise, the calibration error
duration_s: 32
settle_s: 0             # statistics from the moment contact is steady (approach_s)
force_ramp_s: 1.0       # f_d ramps from the force measured at contact to the task's
plant:
  timestep: 0.0005      # the drive train's torque loop runs at 2 kHz
  drive: true
  sponge_friction: 0.15       # soapy chain
  contact_solref: "0.02 1"    # compliant sponge (docs/control.md)
  chain: {mass: 0.3, length: 0.5, half_width: 0.015}
  # The chain's frame at rest: on its axis at the gripped end (y = 0.25 m), z along the chain
  # (−y), x down; its top face at z = 0.855 m. Two posts 20 mm wide (the chain is 30 mm).
  stand: {chain: {position: [0.65, 0.25, 0.84], axes: {x: [0, 0, -1], y: [1, 0, 0]}}, posts: [0.12, 0.40], post_width: 0.02}
initial:
  # Home, clear of the stand: A above and behind the gripped end, B on the robot's side.
  gripper: {position: [0.5, 0.3, 1.05], axes: {x: [0, 0, -1], y: [1, 0, 0]}}
  relative: {position: [0.05, -0.05, 0.35], axes: {x: [1, 0, 0], y: [0, 0, -1]}}
task:   # chain_cleaning.yaml's, from the contact pose the camera found
  position_axes: [1, 0, 1]
  orientation_axes: [1, 1, 1]
  wrench: [0, 10, 0, 0, 0, 0]
  trajectory: {axis: 2, kind: sin, amplitude: 0.12, omega: 1.26}
sensor:
  {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0.0, delay_cycles: 0, offset: [1.5, -2.0, 3.0, 0.05, -0.08, 0.03]}
markers:   # m along the chain from its gripped end, and across its top face
  grip: {along: [0.04, 0.06], across: [-0.003, 0.003]}    # under the gripper's fingers
  clean: {along: [0.26, 0.30], across: [-0.003, 0.003]}   # the sponge wipes ±0.12 m about it, 4 cm or more from the far end
camera:
  # The calibrated optical frame (x right, y down, z forward): on a mast in front of the robot,
  # 0.95 m from the chain's middle, 40° from the vertical.
  pose: {position: [1.260650, 0.0, 1.582742], axes: {x: [0, 1, 0], y: [0.766044443, 0, -0.642787610]}}
  fovy_deg: 43          # Kinect v1: 57° x 43° at 640 x 480
  resolution: [640, 480]
  rate_hz: 30
  noise: {enabled: true}                                   # Nguyen et al. 2012 (docs/vision.md)
  calibration_error: {position_m: 0.002, rotation_deg: 0.1}  # the camera as mounted is off by this
perception:   # docs/vision.md's thresholds, but:
  max_saturation: 15       # foam is white (S about 5); the bluish floor has S about 29
sequence:
  tool_axes: {x: [1, 0, 0], y: [0, 0, -1]}   # the sponge in {2} at contact: z3 along y2, into the chain
  lift: 0.06              # A lifts the chain off the stand before the task (its task pose: 0.9 m high)
  confirm_frames: 3
  perceive_timeout_s: 2
  clearance: 0.08
  standoff: 0.04
  max_speed: 0.15
  descend_speed: 0.04
  guarded_speed: 0.02
  contact_threshold_N: 2.0
  contact_debounce_s: 0.024
  free_motion: {absolute_kp: [1000, 1000, 1000, 10, 10, 10], absolute_kd: [60, 60, 60, 0.3, 0.3, 0.3]}
configurations:
  # chain_cleaning.yaml's configurations (their drive models: docs/drive-train.md). Not the
  # drives' friction: compensating it left the wrist joints hunting in free air (A7, B7 at
  # 0.1 rad/s RMS while the arms should hold still; docs/control.md).
  default:
    model_drive_inertia: 0.5
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    kp: [800, 0, 800, 800, 800, 800]
    kv: [45, 0, 45, 45, 45, 45]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    ki_force: [0, 5, 0, 0, 0, 0]
    kd_force: [0, 30, 0, 0, 0, 0]
    integral_limit: [0, 10, 0, 0, 0, 0]
    posture_kp: 25
    posture_kd: 10
    absolute_task: true
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
  default_1khz:
    model_drive_inertia: none
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    kp: [4000, 0, 4000, 4000, 4000, 4000]
    kv: [126, 0, 126, 126, 126, 126]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    ki_force: [0, 5, 0, 0, 0, 0]
    kd_force: [0, 30, 0, 0, 0, 0]
    integral_limit: [0, 10, 0, 0, 0, 0]
    posture_kp: 25
    posture_kd: 10
    absolute_task: true
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
disturbances:   # chain_cleaning.yaml's; times from the start of the wiping
  horizontal:
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 1, 0], amplitude: 0.16, period_s: 8}]}
  vertical:
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 0, 1], amplitude: 0.16, period_s: 8}]}
  both_nullspace:
    attractor: {stiffness: 300, damping: 40, start_s: 2,
                components: [{axis: [0, 1, 0], amplitude: 0.14, period_s: 8}, {axis: [0, 0, 1], amplitude: 0.12, period_s: 5}]}
    push: {link: lwr_link_4, force: [0, 0, 30], start_s: 3, period_s: 4}
# What every run of Experiment 1 must meet (README.md, docs/vision.md), from steady contact on:
# metrics.json's targets_met and targets_missed, the summary's targets column.
targets:
  force_mean_error_max_N: 0.5                       # mean force within 0.5 N of f_d
  force_rms_error_max_N: {125: 1.5, 1000: 1.0}
  contact_fraction_min: 0.99
  position_rms_error_max_m: {125: 0.010, 1000: 0.005}
  reference_travel_min_m: 0.1                       # runs with a disturbance: the operator moves A
  contact_onset_peak_max_N: 15                      # from the first touch to steady contact
runs:
  - {configuration: default, rate_hz: 125, disturbance: [none, horizontal, vertical, both_nullspace]}
  - {configuration: default_1khz, rate_hz: 1000, disturbance: [none, horizontal, vertical, both_nullspace]}
