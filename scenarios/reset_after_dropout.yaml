# The operator's reset ends a latched fault. The depth sensors go silent for 1 s (2.0 to 3.0 s),
# as in sensor_dropout.yaml: the scale reaches 0 within safety.timeouts.human_points_s (0.15 s)
# plus a heartbeat and delivery, and the fault latches. The clouds are back at 3.0 s, but a
# latched fault waits for a reset: fault_stop until the operator resets at 3.5 s (`resets`).
# The reset is taken at the next evaluation (a heartbeat, 0.02 s) with every input valid again;
# nobody is in the cell, so the separation is restored at once and the robot may move after
# safety.resume.hold_s (0.5 s): the scale is above 0 by 3.5 + 0.02 + 0.5 s plus a robot step
# and a frame's delivery, within 0.6 s of the reset, and not before the hold (3.99 s).
name: reset_after_dropout
description: "No clouds for 1 s, a latched fault, the operator's reset at 3.5 s"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 3
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
resets: [3.5]
faults:
  - {t_s: 2.0, kind: drop_points, duration_s: 1.0}
expect:
  - {kind: separation_kept}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.25}
  - {kind: mode_is, from_s: 2.3, to_s: 3.49, mode: fault_stop}
  - {kind: scale_between, from_s: 3.5, to_s: 3.99, min: 0.0, max: 0.0}  # the hold
  - {kind: resumes_within, after_s: 3.5, within_s: 0.6}
