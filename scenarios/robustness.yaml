# Robustness sweep (issue 6, docs/reliability.md): the chain-cleaning task of chain_cleaning.yaml
# with the default configuration, over a grid of errors in the controller's model and sensors.
#   build/bin/reldyn sweep scenarios/robustness.yaml --out out/robustness
# 3 x 2 x 2 x 3 x 2 = 72 cases. The plant is always the true dual arm; the errors are in what
# the controller knows: every link's mass and inertia scaled (both arms, tools included), the
# sponge's centre of mass moved along its link's x axis, F/T force noise (σ per axis, each
# control cycle), measurement delay (q, q̇ and F/T, in control cycles) and the control rate.
sweep: robustness
scenario: chain_cleaning.yaml
configuration: default_ideal   # the default before the drive train (nothing of the drives modelled)
disturbance: none
drive: false        # the ideal plant: this sweep is about the controller's model and sensors
                    # (drive_robustness_*.yaml sweeps the drive train)
duration_s: 10
settle_s: 3
tool_com_axis: [1, 0, 0]
min_contact_fraction: 0.95
grid:
  link_mass_error: [-0.2, 0.0, 0.2]
  tool_com_error_m: [-0.01, 0.01]
  ft_noise_N: [0.0, 0.5]
  delay_cycles: [0, 1, 2]
  rate_hz: [125, 1000]
