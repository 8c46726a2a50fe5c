# Limits as constraints (issue #29, docs/constraints.md): the chain-cleaning task of
# chain_cleaning.yaml on the drive-train plant, while an operator drags the chain far (0.35 m
# sideways, 0.30 m up and down) and pushes A's elbow hard, so that the unconstrained law drives
# joints toward and past their limits; `constrained` keeps every joint inside its URDF limit minus
# 0.05 rad, its speed below 0.9 of the limit and its torque within the limit, counting the push the
# momentum observer estimates (external_torque) in its prediction, closing on a limit no faster than
# e^(-t / 0.1 s) (approach_s: the elastic drives deliver a large torque step late) and predicting
# from q̇ without the backward difference's lag (velocity_estimate: second_order).
#   build/bin/reldyn sim scenarios/limits.yaml --out out/limits
scenario: limits
setup: ../models/dual_lwr4.yaml
duration_s: 14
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
  trajectory: {axis: 2, kind: sin, amplitude: 0.12, omega: 1.26}
sensor:   # a real F/T sensor reads an offset: the controllers take their bias at the start (ft_bias)
  {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0.0, delay_cycles: 0, offset: [1.5, -2.0, 3.0, 0.05, -0.08, 0.03]}
configurations:
  unconstrained:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: 0.5
    velocity_estimate: second_order   # the rows predict from q̇: none of the backward difference's half-cycle lag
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
    velocity_estimate: second_order   # the rows predict from q̇: none of the backward difference's half-cycle lag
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
      joint_position: {margin_rad: 0.05, approach_s: 0.1}   # closing on a limit no faster than e^(-t / 0.1 s)
      joint_velocity: {fraction: 0.9}
      torque: true
      latency_cycles: 1   # the plant's FRI latency
      external_torque: true   # the observer's estimate of the push in the prediction
  constrained_1khz:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: none
    velocity_estimate: second_order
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
      joint_position: {margin_rad: 0.05, approach_s: 0.1}
      joint_velocity: {fraction: 0.9}
      torque: true
      latency_cycles: 1   # the plant's FRI latency
      external_torque: true   # the observer's estimate of the push in the prediction
disturbances:
  drag:   # far sideways and up and down, and A's elbow pushed hard
    attractor: {stiffness: 1000, damping: 80, start_s: 2,
                components: [{axis: [0, 1, 0], amplitude: 0.35, period_s: 8}, {axis: [0, 0, 1], amplitude: 0.30, period_s: 5}]}
    push: {link: lwr_link_4, force: [0, 0, 150], start_s: 3, period_s: 4}
# Measured (build/bin/reldyn sim scenarios/limits.yaml, docs/constraints.md#scenario): unconstrained,
# A's joint 6 reaches its stop (min_joint_limit_margin_rad -0.005) and a joint 1.86 x its velocity
# limit; constrained, every joint stays outside the 0.05 rad margin (0.0558 rad from its stop at
# 125 Hz, 0.0505 at 1 kHz) and below 0.88 (125 Hz) and 0.90 (1 kHz) of its velocity limit.
runs:
  - {configuration: [unconstrained, constrained], rate_hz: 125, disturbance: drag}
  - {configuration: constrained_1khz, rate_hz: 1000, disturbance: drag}
