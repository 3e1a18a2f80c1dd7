# The bundled demo: a person walks straight at the robot at 1.6 m/s (ISO 13855 walking speed)
# and stops where the arm sweeps. Physics: the person ends inside the arm's sweep (0.75 m
# from the base; the arm reaches 0.65 m plus its capsule radius, the chest is 0.16 m deep), so
# without a stop the robot would hit them; a correct monitor stops it first. Where the arm
# comes to rest depends on when it stops, so the person may then walk into the stopped arm:
# the promise of SSM, checked here, is that no contact happens while the robot moves.
name: demo
description: "UR5e swinging over the table; a person walks up at 1.6 m/s and stands in its way"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 1
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: walker
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 2.03, xy_m: [-0.75, 0.0], yaw_deg: 0}
expect:
  - {kind: no_moving_contact}
  - {kind: stopped_within, after_s: 1.0, within_s: 1.1}
  - {kind: mode_is, from_s: 2.6, to_s: 5.0, mode: protective_stop}
