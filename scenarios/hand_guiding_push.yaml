# An operator holds the handle of a Panda with the right hand, presses the enabling device and
# guides the tool along an L-shaped path: 20 N sideways (+y in the cell) for 1 s, then 14 N up
# (+z) for 1 s, keeping the enable held throughout.
# Physics: with K_d = 0 the admittance M_d xdd + D_d xd = f moves the tool by the impulse over
# the damping, whatever M_d: (20 N - 2 N deadband) x 1 s / (100 N s/m) = 0.18 m along +y, then
# (14 N - 2 N) x 1 s / (100 N s/m) = 0.12 m along +z, at most 0.18 m/s (under the 0.25 m/s
# limit), and the tool stays where it was left (no spring). The weight of the 0.9 kg tool is
# compensated, so the push up is the operator's alone. The filter and the position loop delay
# the motion but do not change where it ends. The operator's hand and forearm are inside the
# 0.6 m zone the monitor ignores while the enable is held.
name: hand_guiding_push
description: "Hand guiding a Panda by pushing along an L-shaped path; it stays where it is left"
cell: ../config/cells/hand_guiding.yaml
duration_s: 4.5
seed: 21
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.2, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 2.2, xy_m: [1.25, 0.18], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.2, force_n: [0.0, 20.0, 0.0]}
    - {t_s: 2.2, force_n: [0.0, 0.0, 0.0]}
    - {t_s: 2.6, force_n: [0.0, 0.0, 14.0]}
    - {t_s: 3.6, force_n: [0.0, 0.0, 0.0]}
expect:
  - {kind: mode_is, from_s: 1.1, to_s: 4.4, mode: hand_guiding}
  - {kind: tool_moved, from_s: 1.1, to_s: 2.55, displacement_m: [0.0, 0.18, 0.0], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 2.55, to_s: 4.3, displacement_m: [0.0, 0.0, 0.12], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 4.0, to_s: 4.45, displacement_m: [0.0, 0.0, 0.0], tolerance_m: 0.001}
  - {kind: no_contact}
