# A cover within the camera's range (issue 14, review): a board held 0.4 m in front of the
# only camera of cells/single_camera.yaml (beyond its 0.3 m range_min, inside the monitored
# volume) from 1.0 s on, while a person walks head-on into the arm's sweep (frontal_approach's
# walker). Every pixel then sees something nearer than its reference background, which a person
# cannot make (more than 60 % of the pixels; a 2.2 m person reaching up in front of a camera
# makes 0.25): the view is blocked, so the human data are malformed: the scale must reach 0 at
# the first covered frame (captured by 1.0 + 1/30 s, delivered 0.03 s later, a step of the
# robot: 0.066 s after the cover; 0.1 s allowed) and the fault latches; the walker, still
# coming, may then walk into the stopped arm (no_moving_contact). Before the cover the robot
# runs: the start-up stop ends by 0.53 s and the scale rises at 2 per second, so by 0.95 s it
# is at 0.5 or more (the walker still 2 m off). Before, the camera read as healthy and
# the arm ran into the walker at 0.77 m/s (review, reproduced).
name: cover_in_range
description: "The only camera covered 0.4 m in front of its lens while a person walks in"
cell: ../config/cells/single_camera.yaml
duration_s: 5.0
seed: 12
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
      - {t_s: 0.0, xy_m: [-1.42, 2.18], yaw_deg: -57}
      - {t_s: 0.8, xy_m: [-1.42, 2.18], yaw_deg: -57}
      - {t_s: 1.97, xy_m: [-0.41, 0.63], yaw_deg: -57}
faults:
  - {t_s: 1.0, kind: cover_sensor, duration_s: 20.0, range_m: 0.4}
expect:
  - {kind: scale_between, from_s: 0.95, to_s: 1.0, min: 0.5, max: 1.0}
  - {kind: stopped_within, after_s: 1.0, within_s: 0.1}
  - {kind: mode_is, from_s: 1.2, to_s: 5.0, mode: fault_stop}
  - {kind: no_moving_contact}
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
