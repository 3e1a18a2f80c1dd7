# An operator holds the handle of a Panda with the right hand, presses the enabling device and
# guides the tool along an L-shaped path: 5 N sideways (+y in the cell) for 2 s, then 5 N up
# (+z) for 2 s, keeping the enable held throughout.
# Physics: with K_d = 0 the admittance M_d xdd + D_d xd = f moves the tool by the impulse over
# the damping, whatever M_d: (5 N - 2 N deadband) x 2 s / (100 N s/m) = 0.06 m along +y, then
# the same 0.06 m along +z, at 0.03 m/s (under the 0.25 m/s limit), and the tool stays where it
# was left (no spring). The weight of the 0.9 kg tool is compensated, so the push up is the
# operator's alone. The filter and the position loop delay the motion but do not change where
# it ends. The operator's hand and forearm are inside the 0.6 m zone the monitor ignores while
# guiding is active; their upper arm, beyond it, is about 0.47 m from the arm (0.476 m
# measured through the voxels), more than S_p at 0.03 m/s (v_H 2.0 x (T_r 0.05 + the map's age
# at most 0.065 + T_s 0.02 + 0.03 / 2.5) + 0.03 x 0.115 + S_s 0.0002 + Z 0.05 = 0.347 m) plus
# the reaction lag the law adds ((v_H 2.0 + 0.03) x reaction_time_s 0.05 = 0.102 m: a new scale
# takes that long to act): 0.449 m, so the scale stays 1. (At 16 N, 0.14 m/s, it needs 0.56 m:
# the law scales the push down to about 0.05 m/s there.) The push starts at 1.5 s, once the
# scale is 1 (as in hand_guiding_second_person.yaml: the resume hold after the enable ends at
# 0.73 s, the frames with the hands out arrive by 0.83 s, the scale rises to 1 within 0.5 s).
name: hand_guiding_push
description: "Hand guiding a Panda by pushing along an L-shaped path; it stays where it is left"
cell: ../config/cells/hand_guiding.yaml
duration_s: 6.8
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
      - {t_s: 3.5, xy_m: [1.25, 0.06], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.5, force_n: [0.0, 5.0, 0.0]}
    - {t_s: 3.5, force_n: [0.0, 0.0, 0.0]}
    - {t_s: 3.9, force_n: [0.0, 0.0, 5.0]}
    - {t_s: 5.9, force_n: [0.0, 0.0, 0.0]}
expect:
  - {kind: mode_is, from_s: 1.4, to_s: 6.7, mode: hand_guiding}
  - {kind: scale_between, from_s: 1.4, to_s: 6.7, min: 1.0, max: 1.0}
  - {kind: tool_moved, from_s: 1.4, to_s: 3.85, displacement_m: [0.0, 0.06, 0.0], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 3.85, to_s: 6.6, displacement_m: [0.0, 0.0, 0.06], tolerance_m: 0.003}
  - {kind: tool_moved, from_s: 6.3, to_s: 6.75, displacement_m: [0.0, 0.0, 0.0], tolerance_m: 0.001}
  - {kind: no_contact}
