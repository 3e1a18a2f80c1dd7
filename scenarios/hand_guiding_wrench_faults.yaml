# Hand guiding with a failing force/torque sensor. At t = 1.6 s one axis of the wrench turns NaN
# for 0.1 s while the operator pushes: the monitor must stop the guided motion in its next cycle
# (zero joint velocity command, scale 0) and latch a fault stop: nobody sends a reset here, so it
# stays stopped although the wrench is valid again from 1.7 s and the enable is still held.
name: hand_guiding_wrench_faults
description: "A NaN wrench during hand guiding: immediate stop, latched fault"
cell: ../config/cells/hand_guiding.yaml
duration_s: 2.6
seed: 24
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.2, force_n: [0.0, 0.0, 12.0]}
faults:
  - {t_s: 1.6, kind: nan_wrench, duration_s: 0.1}
expect:
  - {kind: mode_is, from_s: 1.1, to_s: 1.59, mode: hand_guiding}
  - {kind: guiding_stops_within, after_s: 1.6, within_s: 0.006}
  - {kind: stopped_within, after_s: 1.6, within_s: 0.006}
  - {kind: mode_is, from_s: 1.62, to_s: 2.55, mode: fault_stop}
  - {kind: tool_moved, from_s: 1.8, to_s: 2.55, displacement_m: [0.0, 0.0, 0.0], tolerance_m: 0.0005}
