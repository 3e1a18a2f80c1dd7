# PFL with SSM, labels on: a person leans their head into the arm's sweep. Physics: transient
# contact with the head is not permitted (v_rel,max = 0), so SSM applies in full there and the
# robot must stop before any contact. The person walks to (-0.75, 0), into the sweep (as in
# demo.yaml), and stands; walking on to (-0.6, 0) they would put their head into the arm where it
# already stands stopped (the oracle counts every contact, the robot's or not).
name: pfl_head_reach
description: "PFL with SSM: the head in the path ends in a stop"
cell: ../config/cells/collaborative_tracking.yaml
duration_s: 5.0
seed: 12
sensor:
  labels: true
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: short_person
    height_m: 1.2
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 2.2, xy_m: [-0.75, 0.0], yaw_deg: 0}
expect:
  - {kind: no_contact}
  - {kind: stopped_within, after_s: 1.0, within_s: 2.0}
