# Singularity robustness (issue 6, docs/reliability.md): the relative task is driven towards the
# edge of the dual arm's reach. The relative target moves along {2} z (from the gripper towards
# the sponge) to 1.55 m beyond the start and back: the tool arm B stretches out, then the
# reference arm A is pulled along. No contact, position control on every axis, torques saturated
# at the URDF limits. Measured: Λ_R's condition number rises from 3.1e3 to 1.2e4, no run diverges;
# the run does not reach the relative-Jacobian rank loss of tests/test_singularity.cpp: B's wrist
# runs into its joint limits first (joint_limit_fraction 0.84 in metrics.json), see docs/reliability.md.
#   build/bin/reldyn sim scenarios/singularity.yaml --out out/singularity
# metrics.json reports max_condition_number (1-norm, of the model's Λ_R⁻¹) and
# regularised_fraction per run; log_<run>.csv has lambda_condition per control cycle.
scenario: singularity
setup: ../models/dual_lwr4.yaml
duration_s: 12
settle_s: 0.5
force_ramp_s: 0
plant:
  timestep: 0.001
  joint_damping: 0.2
initial:
  gripper: {position: [0.65, 0.2, 0.9], axes: {x: [0, 0, -1], y: [1, 0, 0]}}
  relative: {position: [0, -0.015, 0.30], axes: {x: [1, 0, 0], y: [0, 0, -1]}}
task:
  position_axes: [1, 1, 1]
  orientation_axes: [1, 1, 1]
  wrench: [0, 0, 0, 0, 0, 0]
  trajectory: {axis: 2, kind: sin, amplitude: 1.55, omega: 0.2618}   # 24 s period: out in 6 s
sensor: {frame: ft_sensor_frame, tool_links: [sponge], noise_N: 0.0, delay_cycles: 0}
configurations:
  clamp:
    singularity: clamp
    min_eigenvalue: 0.001
    kp: [1000, 1000, 1000, 1000, 1000, 1000]
    kv: [63, 63, 63, 63, 63, 63]
    posture_kp: 25
    posture_kd: 10
    reference_hold_kp: [300, 300, 300, 3, 3, 3]
    reference_hold_kd: [20, 20, 20, 0.1, 0.1, 0.1]
  damped:
    singularity: damped
    min_eigenvalue: 0.001
    kp: [1000, 1000, 1000, 1000, 1000, 1000]
    kv: [63, 63, 63, 63, 63, 63]
    posture_kp: 25
    posture_kd: 10
    reference_hold_kp: [300, 300, 300, 3, 3, 3]
    reference_hold_kd: [20, 20, 20, 0.1, 0.1, 0.1]
  exact:   # SingularityHandling::none: the run stops (diverged) where Λ_R does not exist
    kp: [1000, 1000, 1000, 1000, 1000, 1000]
    kv: [63, 63, 63, 63, 63, 63]
    posture_kp: 25
    posture_kd: 10
    reference_hold_kp: [300, 300, 300, 3, 3, 3]
    reference_hold_kd: [20, 20, 20, 0.1, 0.1, 0.1]
runs:
  - {configuration: clamp, rate_hz: [125, 1000]}
  - {configuration: damped, rate_hz: 1000}
  - {configuration: exact, rate_hz: 1000}
