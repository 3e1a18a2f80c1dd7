# OPEN (issue 13, the law; found by the review of item 3): this scenario passes separation_kept
# now (0.016 m to spare beyond Z_d; it failed by 0.080 m before the law took a new scale's
# reaction lag), but the check at the measured speed fires a protective stop while the robot
# obeys (by up to 12 mm at 2.2 s), so Scenario.EveryBundledScenarioKeepsTheSeparationAtThe
# MeasuredSpeed would fail with it bundled. The folded UR5e of folded_fast_turn.yaml sweeps
# joint 1 once from -6 to 6 rad at 3 rad/s (no waypoint on the way, so no turn slows it), and a
# walker at 1.6 m/s (ISO 13855) arrives at the elbow's sweep. The law lowers the scale faster
# than the joint-limited robot can follow (the elbow brakes at 10 rad/s^2 x 0.373 m =
# 3.7 m/s^2 after its 10 ms delay); it adds S_l = (v_H + v) x reaction_time_s for the time a
# new scale takes to act, but not the time the robot then takes to slow to the new speed,
# while the person still comes on (a prototype that added it cut the mean scale of the bundled
# scenarios by a sixth to four fifths, docs/safety-case.md). Run: build/src/app/cobot-guard run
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
