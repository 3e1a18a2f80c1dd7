# One of the default cell's two cameras (`opposite`) is blind (every pixel 40 m away, beyond range_max_m 6 m: a hole, a camera turned to the ceiling) for 1 s from 2 s, while the
# other keeps sending (issue 14: a reference background per camera). Before, the monitor read
# such a frame as an empty cell: scale 1.0. Every pixel sees farther than its background: more than
# background.max_mismatch_fraction (5 %) of its pixels count against it, so its frame is
# malformed human data: the scale must reach 0 at its first such frame (33 ms) plus delivery
# and a cycle, well within 0.25 s; the fault latches (no reset is sent).
name: blind_sensor
description: "One of two cameras: blind sensor"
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
  - {t_s: 2.0, kind: blind_sensor, duration_s: 1.0, sensor: opposite}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.1}
  - {kind: mode_is, from_s: 2.3, to_s: 4.0, mode: fault_stop}
