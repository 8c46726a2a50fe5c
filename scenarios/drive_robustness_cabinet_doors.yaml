# Experiment 2 (cabinet_doors.yaml, J_R, our configuration per rate) across the LWR drive train's uncertainty, as
# drive_robustness_chain_cleaning.yaml: plant rotor inertias scaled, viscous and Coulomb friction
# on every joint, a measurement delay on top of the 1-cycle command latency, both control rates.
#   build/bin/reldyn sweep scenarios/drive_robustness_cabinet_doors.yaml --out results/sweeps/drive_robustness_cabinet_doors
# 4 x 3 x 3 x 2 x 2 = 144 cases.
sweep: drive_robustness_cabinet_doors
scenario: cabinet_doors.yaml
configuration: {125: default, 1000: default_1khz}
min_contact_fraction: 0.98
grid:
  plant_armature_scale: [0, 0.5, 1, 2]
  plant_viscous: [0.2, 0.5, 1.0]
  plant_coulomb: [0, 0.3, 0.6]
  delay_cycles: [0, 1]
  rate_hz: [125, 1000]
