# Experiment 1 (chain_cleaning.yaml, the operator's hardest disturbance) across the LWR drive
# train's uncertainty (docs/drive-train.md, models/README.md): the plant's rotor inertias scaled,
# its viscous and Coulomb friction set on every joint of both arms, a measurement delay on top of
# the robot controller's 1-cycle command latency, and both control rates — each rate with our
# configuration for it. The controller's drive model does not follow the plant (125 Hz: half the
# nominal rotor inertia; 1 kHz: none), so every case is a model error.
#   build/bin/reldyn sweep scenarios/drive_robustness_chain_cleaning.yaml --out results/sweeps/drive_robustness_chain_cleaning
# 4 x 3 x 3 x 2 x 2 = 144 cases.
sweep: drive_robustness_chain_cleaning
scenario: chain_cleaning.yaml
configuration: {125: default, 1000: default_1khz}
disturbance: both_nullspace
min_contact_fraction: 0.98
grid:
  plant_armature_scale: [0, 0.5, 1, 2]
  plant_viscous: [0.2, 0.5, 1.0]
  plant_coulomb: [0, 0.3, 0.6]
  delay_cycles: [0, 1]
  rate_hz: [125, 1000]
