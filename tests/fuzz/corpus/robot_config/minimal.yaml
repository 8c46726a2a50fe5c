scenario: s.yaml
configuration: default
cycle_ms: 2
command: {gravity: pc}
arms:
  A: {local: 0.0.0.0:49938, krc: 10.0.0.1}
  B: {local: 0.0.0.0:49939, krc: 10.0.0.2:49938, model: krc}
ft: {sensor: 10.0.1.1, range: [100, 100, 200, 5, 5, 5]}
limits: {torque: 0.3, velocity: 0.2, joint_margin_deg: 5}
watchdog: {min_quality: perfect, max_ft_age_ms: 5}
