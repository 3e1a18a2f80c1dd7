# Joint states stop for 0.5 s. Timeout 0.05 s plus one heartbeat (0.02 s): the scale reaches 0
# within 0.15 s (delivery slack); the fault latches.
name: joint_dropout
description: "No /joint_states for 0.5 s"
cell: ../config/cells/default.yaml
duration_s: 3.5
seed: 4
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: drop_joint_states, duration_s: 0.5}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.15}
  - {kind: mode_is, from_s: 2.2, to_s: 3.5, mode: fault_stop}
