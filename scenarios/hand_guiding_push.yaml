# An operator holds the handle of a Panda with the right hand, presses the enabling device and
# guides the tool along an L-shaped path: 16 N sideways (+y in the cell) for 1 s, then 14 N up
# (+z) for 1 s, keeping the enable held throughout.
# Physics: with K_d = 0 the admittance M_d xdd + D_d xd = f moves the tool by the impulse over
# the damping, whatever M_d: (16 N - 2 N deadband) x 1 s / (100 N s/m) = 0.14 m along +y, then
# (14 N - 2 N) x 1 s / (100 N s/m) = 0.12 m along +z, at most 0.14 m/s (under the 0.25 m/s
# limit), and the tool stays where it was left (no spring). The weight of the 0.9 kg tool is
# compensated, so the push up is the operator's alone. The filter and the position loop delay
# the motion but do not change where it ends. The operator's hand and forearm are inside the
# 0.6 m zone the monitor ignores while guiding is active; their upper arm, beyond it, is about
# 0.47 m from the arm, more than S_p at 0.14 m/s (v_H 2.0 x (T_r 0.05 + the map's age at most
# 0.065 + T_s 0.02 + 0.14 / 2.5) + 0.14 x 0.115 + S_s 0.007 + Z 0.05 = 0.455 m), so the scale
# stays 1 (a faster push, 20 N, would be scaled down by a few per cent there). The push starts
# at 1.5 s, once the scale is 1 (as in hand_guiding_second_person.yaml: the resume hold after
# the enable ends at 0.73 s, the frames with the hands out arrive by 0.83 s, the scale rises to
# 1 within 0.5 s).
name: hand_guiding_push
description: "Hand guiding a Panda by pushing along an L-shaped path; it stays where it is left"
cell: ../config/cells/hand_guiding.yaml
duration_s: 4.8
seed: 21
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.5, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 2.5, xy_m: [1.25, 0.14], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.5, force_n: [0.0, 16.0, 0.0]}
    - {t_s: 2.5, force_n: [0.0, 0.0, 0.0]}
    - {t_s: 2.9, force_n: [0.0, 0.0, 14.0]}
    - {t_s: 3.9, force_n: [0.0, 0.0, 0.0]}
expect:
  - {kind: mode_is, from_s: 1.4, to_s: 4.7, mode: hand_guiding}
  - {kind: tool_moved, from_s: 1.4, to_s: 2.85, displacement_m: [0.0, 0.14, 0.0], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 2.85, to_s: 4.6, displacement_m: [0.0, 0.0, 0.12], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 4.3, to_s: 4.75, displacement_m: [0.0, 0.0, 0.0], tolerance_m: 0.001}
  - {kind: no_contact}
