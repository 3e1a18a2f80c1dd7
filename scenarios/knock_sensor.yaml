# One of the default cell's two cameras (`opposite`) is knocked at 2 s: its pose turns by
# 3 degrees about its image x axis and stays (issue 14). Its frames then show its reference
# background shifted: more than 5 % of its pixels see farther than the floor or table there
# (test_background measures 0.36 at 3 degrees about x, and 3 degrees is the smallest tilt caught
# in every direction), so they are malformed human data: the scale must reach 0 at its first
# knocked frame (33 ms) plus delivery and a cycle, within 0.1 s; latched, and the knock stays.
name: knock_sensor
description: "One of two cameras knocked by 3 degrees"
cell: ../config/cells/default.yaml
duration_s: 4.0
seed: 3
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: knock_sensor, angle_deg: 3.0, sensor: opposite}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.1}
  - {kind: mode_is, from_s: 2.3, to_s: 4.0, mode: fault_stop}
