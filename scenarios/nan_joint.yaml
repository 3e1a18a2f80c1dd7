# A non-finite joint position for 0.2 s: an invalid input, so a stop within one cycle plus
# delivery, latched.
name: nan_joint
description: "NaN in /joint_states"
cell: ../config/cells/default.yaml
duration_s: 3.5
seed: 5
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: nan_joint_state, duration_s: 0.2}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.05}
  - {kind: mode_is, from_s: 2.1, to_s: 3.5, mode: fault_stop}
