# `reldyn robot` on Experiment 1 (chain cleaning), against the emulator on this machine
# (docs/robot.md). In one terminal:
#   reldyn emulate scenarios/chain_cleaning.yaml --fri A=127.0.0.1:49938,B=127.0.0.1:49939 --ft 49152
# in another:
#   reldyn robot examples/robot/chain_cleaning_emulated.yaml --duration 20 --stats robot_stats.json
# For the real robot, copy this file and change the addresses, the sensor's counts and range,
# and start with low limits (docs/robot.md, first-run checklist).
scenario: ../../scenarios/chain_cleaning.yaml   # setup, task, F/T frame and tool: as simulated
configuration: default                          # the scenario's tuned configuration, as is
cycle_ms: 8                                     # friOpen(8) on both KRCs: the paper's 125 Hz
command:
  gravity: krc          # the KRC compensates gravity (its model + load data); τ goes out without g
  joint_damping: 0.7    # sent with stiffness 0: pure torque control
velocity_lowpass_hz: 0  # q̇ = backward difference of the measured positions
arms:
  A: {local: 127.0.0.1:49938, krc: 127.0.0.1, model: reldyn}   # reference arm (chain)
  B: {local: 127.0.0.1:49939, krc: 127.0.0.1, model: reldyn}   # tool arm (sponge, F/T)
ft:
  sensor: 127.0.0.1:49152
  local: 127.0.0.1:0
  counts_per_force: 1000000
  counts_per_torque: 1000000
  frame: ft_sensor_frame                # B's link the sensor reports in
  range: [290, 290, 580, 10, 10, 10]    # N, N·m: an ATI Mini45's calibration
limits: {torque: 1.0, velocity: 0.8, joint_margin_deg: 2}
watchdog:
  max_measurement_age_cycles: 3   # on a lossy link raise it: k losses in a row occur with p^k per cycle
  min_quality: ok
  max_ft_age_ms: 20
  ramp_up_s: 0.2
  ramp_down_s: 0.5
  start_timeout_s: 20
  stop_timeout_s: 2
realtime_priority: 80
log: robot_log.csv      # in the working directory
