# Two people: one walks past 2.2 m away, the other walks into the arm's sweep. Physics: the
# second ends 0.5 m from the base, where the swinging arm passes through their body, so the
# robot must come to a stop before any contact; the first alone would never need a slow-down.
name: two_people
description: "One passes far away, one walks into the sweep"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 8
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
      - {t_s: 0.0, xy_m: [-2.0, -2.2], yaw_deg: 0}
      - {t_s: 5.0, xy_m: [1.5, -2.2], yaw_deg: 0}
  - id: walker
    height_m: 1.65
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.5], yaw_deg: -20}
      - {t_s: 1.5, xy_m: [-2.4, 0.5], yaw_deg: -20}
      - {t_s: 2.6, xy_m: [-0.5, 0.0], yaw_deg: -20}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
  - {kind: stopped_within, after_s: 1.5, within_s: 2.0}
