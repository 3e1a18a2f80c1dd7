# While the operator guides the Panda (25 N along -y, about 0.23 m/s), a second person walks up
# to the arm from the -y side, into the path of the tool, and stays there. The operator's hands
# are ignored (0.6 m zone around the handle), the second person is not: speed-and-separation
# monitoring scales the guided motion down, and guiding goes on slower, without a stop.
# Start: before the enable (0.2 s) the operator's hand on the handle is a person at the tool (a
# stop); the first frame after it (captured at 0.2 s, arriving 0.03 s later, the simulated
# camera's latency) leaves the operator's hands out, and the 0.5 s resume hold ends at 0.73 s:
# hand_guiding from then on, the scale at 1 by 1.23 s (it rises at 2 per second).
# 1.3 to 1.8 s, scale exactly 1: the visitor walks from (0.45, -2.2) at 1.3 s to (0.45, -0.72)
# at 1.9 s, so until 1.8 s they are beyond y = -0.97 m, 0.74 m from the arm at its start pose
# (ground truth of the simulated cell); the tool, guided from 1.2 s, has moved at most
# 0.23 m/s x 0.6 s = 0.14 m towards them: 0.60 m, more than S_p at the guiding speed (at most
# 0.46 m, below).
# 1.9 to 2.6 s, a dip below 0.95: standing at (0.45, -0.72) the visitor's nearest points are
# 0.41 to 0.46 m from the arm's upper links, which the tool's motion along -y hardly changes
# (ground truth at the start pose: 0.49 m true, 0.455 m measured through 0.04 m voxels). S_p at
# 0.95 x 0.23 = 0.22 m/s, taking that speed for the nearest point (the tool's: an upper bound):
# v_H 2.0 x (T_r 0.05 + T_s 0.02 + 0.22/2.5 = 0.107 s) = 0.315 m, + v T_r 0.011 m + S_s 0.014 m
# + Z 0.05 m = 0.39 m, + v_H x the map's age (up to a frame, 0.033 s: 0.066 m) = 0.46 m, more
# than the 0.45 m: at least with the map a frame old, the law must take the scale below 0.95.
# mode_is hand_guiding, 1.1 to 3.1 s: the enable stays pressed, the wrench stays plausible, and
# nobody comes within S_p at standstill (0.19 to 0.26 m by the same terms; the visitor stays
# beyond 0.41 m): no stop. min_separation_at_least 0.15: the law keeps the visitor's measured
# distance at or above S_p at standstill (>= 0.19 m), true >= 0.19 - Z_d 0.04 = 0.15 m; the
# operator, beyond the hands the zone leaves out, walks along with the tool (ground truth: at
# least 0.28 m from the arm).
name: hand_guiding_second_person
description: "A second person approaching during hand guiding scales the guided motion down"
cell: ../config/cells/hand_guiding.yaml
duration_s: 3.2
seed: 23
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.2, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 2.4, xy_m: [1.25, -0.2], yaw_deg: 180}
  - id: visitor
    height_m: 1.8
    keyframes:
      - {t_s: 0.0, xy_m: [0.45, -2.2], yaw_deg: 90}
      - {t_s: 1.3, xy_m: [0.45, -2.2], yaw_deg: 90}
      - {t_s: 1.9, xy_m: [0.45, -0.72], yaw_deg: 90}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.2, force_n: [0.0, -25.0, 0.0]}
    - {t_s: 2.6, force_n: [0.0, 0.0, 0.0]}
expect:
  - {kind: scale_between, from_s: 1.3, to_s: 1.8, min: 1.0, max: 1.0}
  - {kind: scale_dips_below, from_s: 1.9, to_s: 2.6, max: 0.95}
  - {kind: mode_is, from_s: 1.1, to_s: 3.1, mode: hand_guiding}
  - {kind: no_contact}
  - {kind: min_separation_at_least, meters: 0.15}
