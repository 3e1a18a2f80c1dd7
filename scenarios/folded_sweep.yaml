# Issue 13, the law (found by the review of item 3; bundled since the law takes a new scale's
# reaction lag): the folded UR5e of folded_fast_turn.yaml sweeps joint 1 once from -6 to 6 rad
# at 3 rad/s (no waypoint on the way, so no turn slows it), and a walker at 1.6 m/s (ISO 13855)
# arrives at the elbow's sweep. The law lowers the scale faster than the joint-limited robot
# can follow (the elbow brakes at 10 rad/s^2 x 0.373 m = 3.7 m/s^2 after its 10 ms delay), and
# a new scale acts only after the robot's reaction time: the law used to hold D >= S_p(alpha v)
# as if the robot already ran at alpha v, and this run failed separation_kept by 0.080 m beyond
# Z_d. The law now adds S_l = (v_H + v) x reaction_time_s (v_H 2.0, v at least the scales in
# flight times the nominal speed). Physics: separation_kept judges the simulated robot's true
# stop within its joint limits; stops_when_too_close and no_moving_contact as in demo.yaml.
name: folded_sweep
description: "UR5e folded, one long sweep of joint 1 at 3 rad/s; a walker arrives at the elbow"
cell: ../config/cells/default.yaml
duration_s: 6.0
seed: 31
robot:
  trajectory:
    - {t_s: 0.0, q: [-6.0, -0.5, 2.9, 0.0, 1.5708, 0.0]}
    - {t_s: 4.0, q: [6.0, -0.5, 2.9, 0.0, 1.5708, 0.0]}
humans:
  - id: walker
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.19, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 2.3, xy_m: [-0.62, 0.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
