# The operator pushes the Panda's handle 20 N along +y and releases the enabling device in the
# middle of the motion (t = 1.8 s) while still pushing. The monitor must answer the release with
# a zero joint velocity command in the cycle that takes it: in lockstep the robot has it at its
# next step, one robot period (2 ms) later (within_s 0.0021: one period and rounding).
# The position loop (30 Hz) then holds the robot within v / (2 pi 30 Hz) = 1 mm of where the
# command stopped, so from 0.1 s after the release the tool does not move. Released, the
# operator's hand at the handle is a person touching the robot again: protective stop.
name: hand_guiding_release
description: "Enable released mid-motion: zero command at once, robot holds, protective stop"
cell: ../config/cells/hand_guiding.yaml
duration_s: 3.0
seed: 22
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.2, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.8, xy_m: [1.25, 0.1], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
    - {t_s: 1.8, pressed: false}
  push:
    - {t_s: 1.2, force_n: [0.0, 20.0, 0.0]}
expect:
  - {kind: mode_is, from_s: 1.1, to_s: 1.79, mode: hand_guiding}
  - {kind: guiding_stops_within, after_s: 1.8, within_s: 0.0021}
  - {kind: tool_moved, from_s: 1.9, to_s: 2.95, displacement_m: [0.0, 0.0, 0.0], tolerance_m: 0.0005}
  - {kind: mode_is, from_s: 2.0, to_s: 2.95, mode: protective_stop}
