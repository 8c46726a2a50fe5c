# The distance between the arms as a constraint (issue #29 (b), docs/constraints.md#distance-between-the-arms):
# the chain-cleaning task of limits.yaml on the drive-train plant, its relative trajectory taking
# B's sponge up the chain to A's gripper (0.30 m to 0.04 m along it, once, and back), so that the
# unconstrained arms' tools and wrists meet; `constrained` and `constrained_1khz` keep every
# capsule pair of the forearms and wrists (and each arm and the torso) 5 cm apart and the joints
# inside their limits. One task per scenario file: (a), the operator dragging the chain, is limits.yaml.
#   build/bin/reldyn sim scenarios/limits_arms.yaml --out out/limits_arms
scenario: limits_arms
setup: ../models/dual_lwr4.yaml
duration_s: 9
settle_s: 3
force_ramp_s: 1.0
plant:
  timestep: 0.0005            # the drives' torque loops run at 2 kHz (models/README.md)
  drive: true                 # the LWR 4+ drive train and robot controller (FRI: 1 cycle latency)
  sponge_friction: 0.15       # soapy chain
  contact_solref: "0.02 1"    # compliant sponge (see docs/control.md: the relative inertia is light)
  chain: {mass: 0.3, length: 0.5, z_start: 0.03, half_width: 0.015}
initial:
  # {2}: z along the chain (pointing right, −y world), y towards it from the tool (forward, +x).
  gripper: {position: [0.65, 0.2, 0.9], axes: {x: [0, 0, -1], y: [1, 0, 0]}}
  # {3} in {2}: sponge touching the chain's near face (y = −0.015), 0.30 m along it, z3 = y2.
  relative: {position: [0, -0.015, 0.30], axes: {x: [1, 0, 0], y: [0, 0, -1]}}
task:
  position_axes: [1, 0, 1]
  orientation_axes: [1, 1, 1]   # our configurations may hold orientation; the paper's does not
  wrench: [0, 10, 0, 0, 0, 0]
  # z of {3} in {2}: 0.30 − 0.26 sin(0.4 t): closest (0.04 m) at t = 3.9 s, back at 0.30 m at 7.9 s,
  # 0.42 m at the end (the chain is 0.5 m long).
  trajectory: {axis: 2, kind: sin, amplitude: 0.26, omega: 0.4, phase_deg: 180}
sensor:   # a real F/T sensor reads an offset: the controllers take their bias at the start (ft_bias)
  {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0.0, delay_cycles: 0, offset: [1.5, -2.0, 3.0, 0.05, -0.08, 0.03]}
configurations:
  unconstrained:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: 0.5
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
  constrained:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: 0.5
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
    constraints:
      joint_position: {margin_rad: 0.05}
      joint_velocity: {fraction: 0.9}
      torque: true
      latency_cycles: 1   # the plant's FRI latency
      arm_distance: {min_m: 0.06, pairs: auto}   # 1 cm above the 5 cm to keep: the model is not the plant
  constrained_1khz:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: none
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
    constraints:
      joint_position: {margin_rad: 0.05}
      joint_velocity: {fraction: 0.9}
      torque: true
      latency_cycles: 1   # the plant's FRI latency
      arm_distance: {min_m: 0.06, pairs: auto}   # 1 cm above the 5 cm to keep: the model is not the plant
runs:
  - {configuration: [unconstrained, constrained], rate_hz: 125, disturbance: none}
  - {configuration: constrained_1khz, rate_hz: 1000, disturbance: none}
