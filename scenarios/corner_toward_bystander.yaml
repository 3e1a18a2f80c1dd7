# Bundled since the law takes a new scale's reaction lag (it was open: the elbow gathered speed
# out of the turn at scale 1 and the check at the measured speed fired a protective stop on the
# obeying robot, by up to 12 mm). It passes now because the lag holds the scale lower (mean
# about 0.3) as the elbow comes round, not because the law bounds a program's acceleration,
# which it does not (docs/safety-case.md); Scenario.EveryBundledScenarioKeepsTheSeparationAt
# TheMeasuredSpeed holds here.
# Issue 13 item 3, the corner: the folded UR5e of folded_fast_turn.yaml turns joint 1 between
# -1.5 and 1.5 rad at 3 rad/s, and a bystander stands still at (-1.1, -0.37) m, straight ahead
# of the elbow as it leaves the turn at q1 = 1.5. Physics (`cobot-guard model
# config/robots/ur5e.yaml --q 1.5,-0.5,2.9,0,1.5708,0`, link 2's frame): there the elbow is at
# (-0.026, -0.372) m in the base frame, 0.373 m from joint 1's axis and 1.17 m above the floor;
# before the turn it moves along +x, away from the bystander, and after it along -x, at them,
# picking up speed from rest at 10 rad/s^2 x 0.373 m = 3.7 m/s^2 (the plant leaves a waypoint
# within the joints' limits). A monitor that takes the speed of the instant sees the elbow at
# rest, or moving away, just before it comes at the bystander: the hazard of a robot gathering
# speed towards someone. separation_kept judges the simulated robot's true stop with the speed
# it can still gather until the stop takes hold (its rate rising at its limit for a frame, the
# camera's latency and the controller's delay). The bystander stands within S_p of the
# full-speed arm (1.1 m at the elbow's 1.12 m/s) but beyond it at standstill: the arm runs
# scaled, not stopped after the start-up hold. stops_when_too_close and
# no_moving_contact as in demo.yaml.
name: corner_toward_bystander
description: "UR5e folded, fast turn: the elbow leaves its turn straight at a bystander"
cell: ../config/cells/default.yaml
duration_s: 6.0
seed: 31
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
    - {t_s: 1.0, q: [1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
    - {t_s: 2.0, q: [-1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
  loop: true
humans:
  - id: bystander
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-1.1, -0.37], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
