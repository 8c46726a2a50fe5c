# Experiment 1 (chain_cleaning.yaml) with two different arms: the LWR 4+ holds the chain (arm A,
# 7 joints) and a UR5 (arm B, 6 joints, models/lwr4_ur5_sponge.yaml) wipes it with the same F/T
# sensor and sponge. The task, configurations and disturbances are Experiment 1's, unchanged: the
# controller is the same code, sized from the setup; only the arms' own models differ.
scenario: chain_cleaning_lwr4_ur5
setup: ../models/lwr4_ur5_sponge.yaml
duration_s: 20
settle_s: 3
force_ramp_s: 1.0
plant:
  timestep: 0.001
  joint_damping: 0.2          # unmodelled joint friction of the plant (N·m·s/rad)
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
  orientation_axes: [1, 1, 1]
  wrench: [0, 10, 0, 0, 0, 0]
  trajectory: {axis: 2, kind: sin, amplitude: 0.12, omega: 1.26}
sensor:   # a real F/T sensor reads an offset: the controllers take their bias at the start (ft_bias)
  {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0.0, delay_cycles: 0, offset: [1.5, -2.0, 3.0, 0.05, -0.08, 0.03]}
configurations:
  # Ours (docs/control.md): J_R, exact Λ_R, force outside Λ_R, orientation held. The unified law,
  # not unified_projected: the projected law multiplies the motion gains by the eigenvalues of
  # (Λ⁻¹)_ΩΩ Λ_ΩΩ (5.3–5.9 here) whenever the sponge is off the chain, which diverges with
  # one cycle of measurement delay at 125 Hz (docs/reliability.md, robustness sweep). K_p 800,
  # K_v 45 (ζ = 0.8): the sampled PD loop at 125 Hz stays stable with 2 cycles of delay up to a
  # model 1.4× too heavy (K_p 1000, K_v 63: 1.03×).
  default:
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
    posture_kp: 25        # 1/s² (× each arm's joint inertia)
    posture_kd: 10        # 1/s
    absolute_task: true   # the reference arm holds its pose (null space)
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
  # Ours at 1 kHz (per-rate gains): the same law with 5× stiffer relative motion axes
  # (ω = 63 rad/s, ζ = 1; ωT = 0.063 at 1 kHz, 0.5 at 125 Hz would be too close to the sampling
  # limit). The error from sponge friction on the light axes scales with 1/K_p.
  default_1khz:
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
disturbances:
  horizontal:   # the chain dragged sideways with the gripper (Fig. 3 strip 3)
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 1, 0], amplitude: 0.16, period_s: 8}]}
  vertical:     # moved up and down (strip 4)
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 0, 1], amplitude: 0.16, period_s: 8}]}
  both_nullspace:  # both, and the elbow pushed (null-space posture, strip 5)
    attractor: {stiffness: 300, damping: 40, start_s: 2,
                components: [{axis: [0, 1, 0], amplitude: 0.14, period_s: 8}, {axis: [0, 0, 1], amplitude: 0.12, period_s: 5}]}
    push: {link: lwr_link_4, force: [0, 0, 30], start_s: 3, period_s: 4}
# What every run of Experiment 1 must meet (README.md, docs/control.md): metrics.json's
# targets_met and targets_missed, the summary's targets column. Runs marked `expected: fail` are
# expected to miss them.
targets:
  force_mean_error_max_N: 0.5                       # mean force within 0.5 N of f_d
  force_rms_error_max_N: {125: 1.5, 1000: 1.0}
  contact_fraction_min: 0.99
  position_rms_error_max_m: {125: 0.010, 1000: 0.005}
  reference_travel_min_m: 0.1                       # runs with a disturbance: the operator moves A
runs:
  - {configuration: default, rate_hz: 125, disturbance: [none, both_nullspace]}
  - {configuration: default_1khz, rate_hz: 1000, disturbance: [none, both_nullspace]}
