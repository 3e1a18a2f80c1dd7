# PFL with SSM but no labels in the cloud: the body region of the closest point is unknown, so
# the monitor must assume the most restrictive one (no transient contact) and keep the full SSM
# separation: the hand held in the path (as in pfl_hand_reach.yaml) stops the robot without
# contact.
name: pfl_unlabelled
description: "PFL with SSM, unlabelled points: conservative fallback"
cell: ../config/cells/collaborative_tracking.yaml
duration_s: 5.0
seed: 13
sensor:
  labels: false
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
  - {kind: no_contact}
