# While the operator guides the Panda (5 N along -y, 0.03 m/s), a second person walks up
# to the arm from the -y side, into the path of the tool, and stays there. The operator's hands
# are ignored (0.6 m zone around the handle), the second person is not: speed-and-separation
# monitoring scales the guided motion down, and guiding goes on slower, without a stop.
# Start: before the enable (0.2 s) the operator's hand on the handle is a person at the tool (a
# stop); the first frame after it (captured at 0.2 s, arriving 0.03 s later, the simulated
# camera's latency) leaves the operator's hands out, and the 0.5 s resume hold ends at 0.73 s:
# hand_guiding from then on. The frames captured after that (every 1/30 s) arrive by 0.83 s
# with the hands out while guiding is active, and from any value the scale rises to 1 within
# 0.5 s (2 per second): at 1 by 1.33 s; the push starts at 1.5 s.
# S_p at the guiding speed, v = (5 N - 2 N deadband) / (100 N s/m) = 0.03 m/s, taking it for the
# nearest point (the tool's: an upper bound), with the map at its oldest (the camera's 0.03 s
# latency read from the frame's stamp, the 2 ms clock-offset bound, a frame 0.033 s: 0.065 s):
# v_H 2.0 x (T_r 0.05 + 0.065 + T_s 0.02 + v / 2.5) + v x 0.115 + S_s 0.0002 + Z 0.05 = 0.347 m,
# and the law adds the reaction lag, (v_H + v) x reaction_time_s 0.05 = 0.102 m (a new scale
# takes that long to act): 0.449 m; at 0.95 v: 0.447 m. At standstill: 2.0 x (0.115 + 0.02) +
# 0.05 = 0.32 m at most, 0.25 m with the map fresh. (At 16 N, 0.14 m/s, the operator's own upper
# arm at 0.47 m would scale the push down: it needs 0.56 m.)
# 1.6 to 2.1 s, scale exactly 1: the visitor walks from (0.45, -2.2) at 1.6 s to (0.45, -0.65)
# at 2.2 s, so until 2.1 s they are beyond y = -0.91 m, 0.68 m from the arm at its start pose
# (ground truth of the simulated cell); the tool, guided from 1.5 s, has moved at most
# 0.03 m/s x 0.6 s = 0.02 m towards them: 0.66 m, more than 0.449 m. The operator's upper arm,
# beyond the zone, is about 0.47 m from the arm (0.476 m measured): more too.
# 2.2 to 2.9 s, a dip below 0.95: standing at (0.45, -0.65) the visitor is 0.424 m from the arm
# at its start pose (ground truth), nearest to its upper links, which the tool's motion along -y
# hardly changes, and the measured distance through 0.04 m voxels is no more: below S_p at
# 0.95 v with the map at its oldest, plus the lag (0.447 m), which every frame reaches: the law
# must take the scale below 0.95.
# mode_is hand_guiding, 1.1 to 3.4 s: the enable stays pressed, the wrench stays plausible, and
# nobody comes within S_p at standstill (at most 0.32 m; the visitor stays about 0.42 m from the
# upper links): no stop. min_separation_at_least 0.15: the law keeps the visitor's measured distance
# at or above S_p at standstill (>= 0.25 m), true >= 0.25 - Z_d 0.04 = 0.21 m; the operator,
# beyond the hands the zone leaves out, walks along with the tool (ground truth: at least
# 0.28 m from the arm).
name: hand_guiding_second_person
description: "A second person approaching during hand guiding scales the guided motion down"
cell: ../config/cells/hand_guiding.yaml
duration_s: 3.5
seed: 23
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 1.5, xy_m: [1.25, 0.0], yaw_deg: 180}
      - {t_s: 2.9, xy_m: [1.25, -0.042], yaw_deg: 180}
  - id: visitor
    height_m: 1.8
    keyframes:
      - {t_s: 0.0, xy_m: [0.45, -2.2], yaw_deg: 90}
      - {t_s: 1.6, xy_m: [0.45, -2.2], yaw_deg: 90}
      - {t_s: 2.2, xy_m: [0.45, -0.65], yaw_deg: 90}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.5, force_n: [0.0, -5.0, 0.0]}
    - {t_s: 2.9, force_n: [0.0, 0.0, 0.0]}
expect:
  - {kind: scale_between, from_s: 1.6, to_s: 2.1, min: 1.0, max: 1.0}
  - {kind: scale_dips_below, from_s: 2.2, to_s: 2.9, max: 0.95}
  - {kind: mode_is, from_s: 1.1, to_s: 3.4, mode: hand_guiding}
  - {kind: no_contact}
  - {kind: min_separation_at_least, meters: 0.15}
