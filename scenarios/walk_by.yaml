# A person walks past 2 m from the robot base. Physics: the arm's tool stays within 0.7 m of
# the base, so the separation is at least 1.1 m, while S_p at full speed is about 0.82 m (see
# standing_still.yaml): the robot never needs to slow down. Full speed is expected once the
# start-up hold (0.5 s) has passed. A fixed-distance rule (worst-case S_p, 2.38 m) would stop it
# for most of the walk (test_scenario, WalkByIsFasterThanAFixedDistanceRule).
name: walk_by
description: "A person passes at 2 m; the robot keeps full speed"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 2
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: passer
    height_m: 1.8
    keyframes:
      - {t_s: 0.0, xy_m: [-2.0, -2.0], yaw_deg: 0}
      - {t_s: 4.5, xy_m: [1.5, -2.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
  - {kind: min_separation_at_least, meters: 1.0}
  - {kind: scale_between, from_s: 1.5, to_s: 5.0, min: 1.0, max: 1.0}
