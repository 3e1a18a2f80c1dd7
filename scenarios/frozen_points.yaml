# The depth sensor freezes: from 2 s the same cloud is re-sent with new stamps for 1 s. A frozen
# image hides a person who moves: bit-identical frames do not count as fresh, so the scale must
# reach 0 within the human-data timeout (0.15 s) plus a heartbeat and delivery; latched.
name: frozen_points
description: "freeze_points for 1 s"
cell: ../config/cells/default.yaml
duration_s: 4.0
seed: 14
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: freeze_points, duration_s: 1.0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.25}
  - {kind: mode_is, from_s: 2.3, to_s: 4.0, mode: fault_stop}
