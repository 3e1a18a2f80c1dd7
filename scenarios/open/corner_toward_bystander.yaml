# OPEN (issue 13): this scenario passes its own expectations (separation_kept with 0.085 m to
# spare beyond Z_d, no contact), but the law leaves the obeying robot faster than the check at
# the measured speed allows: at 5.05 s the elbow, leaving the turn at scale 1, gathers speed
# from 0.42 to 0.77 m/s in 0.15 s, and the law lowers the scale only from 5.02 s, so that check
# fires a protective stop while the robot obeys (by 3 mm; since that check has no grace and
# the law adds a new scale's reaction lag, by up to 3 mm at 3.46 s). The
# law's nominal speed is the
# measured one over the scale, the program's speed of the instant: a program that accelerates
# (out of a corner, or from rest) outruns it for the robot's reaction time. The fix: bound the
# growth of the nominal speed within the reaction time by the joints' acceleration limits (or
# the measured acceleration) in S_p. Run: build/src/app/cobot-guard run
# scenarios/open/corner_toward_bystander.yaml --direct --timeline /tmp/corner.csv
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
# scaled, not stopped (the run's mean scale is about 0.5). stops_when_too_close and
# no_moving_contact as in demo.yaml.
name: corner_toward_bystander
description: "UR5e folded, fast turn: the elbow leaves its turn straight at a bystander"
cell: ../../config/cells/default.yaml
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
