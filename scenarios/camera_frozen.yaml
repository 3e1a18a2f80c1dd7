# One of the default cell's two cameras (`opposite`) freezes for 1 s (it re-sends its last
# frame, bit for bit, with new stamps) while the other keeps sending (issue 14). A frozen frame
# is no fresh data, so that camera goes stale: its last fresh frame was captured before 2.0 s,
# so the scale must reach 0 within the timeout (0.15 s), a heartbeat of the monitor (0.02 s)
# and the robot's next step (0.002 s): 0.172 s (0.175 allowed); the fault latches.
name: camera_frozen
description: "One of two cameras frozen for 1 s"
cell: ../config/cells/default.yaml
duration_s: 4.0
seed: 15
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: freeze_points, duration_s: 1.0, sensor: opposite}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.175}
  - {kind: mode_is, from_s: 2.3, to_s: 4.0, mode: fault_stop}
