# OPEN (issue 13, the law; found by the review of item 3): this scenario FAILS separation_kept
# by 0.080 m beyond Z_d (at t = 2.23 s). The folded UR5e of folded_fast_turn.yaml sweeps joint
# 1 once from -6 to 6 rad at 3 rad/s (no waypoint on the way, so no turn slows it), and a
# walker at 1.6 m/s (ISO 13855) arrives at the elbow's sweep. The law lowers the scale from
# 0.85 to 0.07 within 0.18 s as the walker closes in, faster than the joint-limited robot can
# follow (the elbow brakes at 10 rad/s^2 x 0.373 m = 3.7 m/s^2 after its 10 ms delay): S_p(alpha
# v) assumes the robot already runs at alpha v, while it still runs faster; the check at the
# measured speed grants the robot its reaction time and trips too late. The fix: keep D >= S_p
# at the speed the robot can still have while it follows a falling scale (braking from the
# measured speed within its joint limits), not at alpha v. Run: build/src/app/cobot-guard run
# scenarios/open/folded_sweep.yaml --direct --timeline /tmp/sweep.csv
name: folded_sweep
description: "UR5e folded, one long sweep of joint 1 at 3 rad/s; a walker arrives at the elbow"
cell: ../../config/cells/default.yaml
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
