# A person stands 1.2 m from the base, outside the arm's sweep (the tool stays within 0.7 m),
# and from 2 s reaches with the right hand (in 0.5 s) to a point the arm sweeps through
# (0.55 m from the base, at tool height). Physics: without a stop the hand would be hit; the robot must be
# stopped with no contact. Unlike ssm_hand_reach.yaml (the same hand there from the start, to
# compare task times with PFL), the hand here arrives suddenly while the arm is at speed: it is
# the reaction to a reach that is tested: no contact, and the scale is 0 whenever the hand is
# within 0.15 m of the arm (stops_when_too_close: S_p at standstill from the cell's constants,
# see demo.yaml), wherever the arm is when the hand arrives.
name: arm_reach
description: "An arm reaches into the workspace"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 9
sensor:
  labels: true
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: reacher
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-1.2, 0.0], yaw_deg: 0}
    reach:
      - {t_s: 2.0, target_m: [-0.55, 0.0, 1.25], hand: right}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
