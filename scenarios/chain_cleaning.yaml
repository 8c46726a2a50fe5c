# Experiment 1 of the paper (section 5.4): chain cleaning. Reference arm A holds a chain (a rigid
# bar along the gripper's z axis), tool arm B wipes it with the sponge: position control on
# relative x and z (x_dz = 0.12 sin(1.26 t) m), force control on relative y (f_dy = +10 N, the
# force the tool applies to the chain), while an operator drags the reference arm around.
scenario: chain_cleaning
setup: ../models/dual_lwr4.yaml
duration_s: 20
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
    model_drive_inertia: 0.5   # half the rotors' nominal apparent inertia (docs/drive-train.md)
    model_drive_inertia_floor: 0.5  # and at least half the nominal one with an identified model (docs/drive-train.md)
    velocity_estimate: second_order  # q̇ without the backward difference's half-cycle lag (docs/drive-train.md)
    kp: [800, 0, 800, 800, 800, 800]
    kv: [35, 0, 35, 35, 35, 35]      # 45 /s lost the sampled loop's margin to FRI's latency (docs/drive-train.md)
    kp_force: [0, 0.2, 0, 0, 0, 0]
    ki_force: [0, 5, 0, 0, 0, 0]
    kd_force: [0, 30, 0, 0, 0, 0]
    integral_limit: [0, 10, 0, 0, 0, 0]
    posture_kp: 25        # 1/s² (× each arm's joint inertia)
    posture_kd: 10        # 1/s
    absolute_task: true   # the reference arm holds its pose (null space)
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
    # A's joint torques (momentum observer): what pushes A beyond the measured tool contact is fed
    # forward out of the relative task, and A's pose gives way to a force on its gripper (a hand).
    disturbance_compensation: true
    yield_damping: 50     # N·s/m
  # Ours at 1 kHz (per-rate gains): the same law with 3.75× stiffer relative motion axes
  # (ω = 55 rad/s, ζ = 0.64; ωT = 0.055 at 1 kHz, 0.5 at 125 Hz would be too close to the
  # sampling limit). The relative task's damping acts on the links through the gear springs: at
  # K_v 126 (K_p 4000, ζ = 1) it fed the drives' own mode on soft gears, below ζ ≈ 0.6 Coulomb
  # friction held a 9 Hz limit cycle (docs/drive-train.md, soft joints at 1 kHz). The error from
  # sponge friction on the light axes scales with 1/K_p. The link-only model
  # (model_drive_inertia: none): with 2 cycles of delay these gains tolerate a model 8.4× too
  # heavy (scripts/sampled_loop.py), and the nominal rotors make the wrists' model 13×
  # heavier than a rotorless plant's (docs/drive-train.md); too light a model only costs stiffness,
  # which these gains can spare.
  default_1khz:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    model_drive_inertia: none
    kp: [3000, 0, 3000, 3000, 3000, 3000]
    kv: [70, 0, 70, 70, 70, 70]      # at most 70 on soft gears, at least ζ 0.6 against Coulomb friction
    kp_force: [0, 0.2, 0, 0, 0, 0]
    ki_force: [0, 5, 0, 0, 0, 0]
    kd_force: [0, 30, 0, 0, 0, 0]
    integral_limit: [0, 10, 0, 0, 0, 0]
    posture_kp: 25
    posture_kd: 10
    absolute_task: true
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
    disturbance_compensation: true
    yield_damping: 50
  # Ours before the drive train: the default with nothing of the drives modelled, for the ideal
  # plant (runs with drive: false, and the robustness sweep of the controller's model and sensors).
  default_ideal:
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    velocity_estimate: second_order
    kp: [800, 0, 800, 800, 800, 800]
    kv: [35, 0, 35, 35, 35, 35]      # with the second-order velocity estimate, as `default`
    kp_force: [0, 0.2, 0, 0, 0, 0]
    ki_force: [0, 5, 0, 0, 0, 0]
    kd_force: [0, 30, 0, 0, 0, 0]
    integral_limit: [0, 10, 0, 0, 0, 0]
    posture_kp: 25
    posture_kd: 10
    absolute_task: true
    absolute_kp: [300, 300, 300, 3, 3, 3]
    absolute_kd: [20, 20, 20, 0.1, 0.1, 0.1]
  # The paper's: eq. 17 inertia, force inside Λ_R, K_pP = 100 on x, z only (orientation and
  # moments uncontrolled), K_pF = 0.2, no integral, no null-space torque, no Coriolis terms.
  # K_v is not published: 2 sqrt(K_p) (critical damping of the ideal loop).
  paper:
    expected: fail   # the paper's gains: diverge or miss the targets (docs/paper-reexamined.md)
    jacobian: relative
    inertia: paper
    force_law: paper
    ft_bias: true
    kp: [100, 0, 100, 0, 0, 0]
    kv: [20, 0, 20, 0, 0, 0]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    orientation_axes: [0, 0, 0]
    coriolis: false
  # the paper's with the exact Λ_R (ablation, docs/paper-reexamined.md)
  paper_exact_inertia:
    expected: fail   # the paper's gains: diverge or miss the targets (docs/paper-reexamined.md)
    jacobian: relative
    inertia: exact
    force_law: paper
    ft_bias: true
    kp: [100, 0, 100, 0, 0, 0]
    kv: [20, 0, 20, 0, 0, 0]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    orientation_axes: [0, 0, 0]
    coriolis: false
  # the paper's with the force outside Λ_R (ablation)
  paper_unified_law:
    expected: fail   # the paper's gains: diverge or miss the targets (docs/paper-reexamined.md)
    jacobian: relative
    inertia: paper
    force_law: unified
    ft_bias: true
    kp: [100, 0, 100, 0, 0, 0]
    kv: [20, 0, 20, 0, 0, 0]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    orientation_axes: [0, 0, 0]
    coriolis: false
  # the paper's gains with both fixes (ablation)
  paper_exact_unified:
    expected: fail   # the paper's gains: diverge or miss the targets (docs/paper-reexamined.md)
    jacobian: relative
    inertia: exact
    force_law: unified
    ft_bias: true
    kp: [100, 0, 100, 0, 0, 0]
    kv: [20, 0, 20, 0, 0, 0]
    kp_force: [0, 0.2, 0, 0, 0, 0]
    orientation_axes: [0, 0, 0]
    coriolis: false
disturbances:
  horizontal:   # the chain dragged sideways with the gripper (Fig. 3 strip 3)
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 1, 0], amplitude: 0.16, period_s: 8}]}
  vertical:     # moved up and down (strip 4)
    attractor: {stiffness: 300, damping: 40, start_s: 2, components: [{axis: [0, 0, 1], amplitude: 0.16, period_s: 8}]}
  both_nullspace:  # both, and the elbow pushed (null-space posture, strip 5)
    attractor: {stiffness: 300, damping: 40, start_s: 2,
                components: [{axis: [0, 1, 0], amplitude: 0.14, period_s: 8}, {axis: [0, 0, 1], amplitude: 0.12, period_s: 5}]}
    push: {link: lwr_link_4, force: [0, 0, 30], start_s: 3, period_s: 4}
  by_hand:  # the same motions by a person's hand on the gripper (the paper's operator), and the push
    attractor: {mode: external_force, stiffness: 300, damping: 40, start_s: 2,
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
  - {configuration: default, rate_hz: 125, disturbance: [none, horizontal, vertical, both_nullspace]}
  # A person's hand on A's gripper (docs/drive-train.md#a-person-moving-the-reference-arm): the
  # momentum observer's estimate keeps it out of the relative task and A's pose gives way to it.
  - {configuration: default, rate_hz: 125, disturbance: by_hand}
  - {configuration: default_1khz, rate_hz: 1000, disturbance: [none, horizontal, vertical, both_nullspace, by_hand]}
  - {configuration: paper, rate_hz: 125, disturbance: [none, horizontal, vertical, both_nullspace]}
  # The ablation at 125 Hz (docs/paper-reexamined.md): eq. 17 or the exact Λ_R × the paper's or
  # the unified force law, on the drive-train plant and on the ideal plant.
  - {configuration: [paper, paper_exact_inertia, paper_unified_law, paper_exact_unified], rate_hz: 125, drive: false}
  - {configuration: [paper_exact_inertia, paper_unified_law, paper_exact_unified], rate_hz: 125}
