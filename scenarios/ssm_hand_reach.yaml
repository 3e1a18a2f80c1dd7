# The same round trip and the same hand in the path as pfl_hand_reach.yaml, under pure SSM
# (default cell). Physics: the hand is in the sweep, so the robot must stop before touching it
# and cannot finish its trip while the hand stays there. Unlike arm_reach.yaml (a sudden reach
# while the arm is at speed), the hand is there from the start: this file is the pure-SSM twin
# of pfl_hand_reach.yaml, whose task time test_scenario compares with this one.
name: ssm_hand_reach
description: "Pure SSM: the same hand in the path stops the robot"
cell: ../config/cells/default.yaml
duration_s: 14.0
seed: 11
sensor:
  labels: true
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
humans:
  - id: reacher
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-1.2, 0.0], yaw_deg: 0}
    reach:
      - {t_s: 0.0, target_m: [-0.55, 0.0, 1.25], hand: right}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
