# A person comes into the arm's sweep, stays 1 s, and walks away. Physics: the robot must be
# stopped while they are in the sweep (no contact while it moves; they may touch it at rest); once they are back beyond 2 m (separation over 1 m, far
# more than S_p at standstill plus the 0.05 m resume margin) it must resume by itself after the
# 0.5 s resume hold, with no reset.
name: approach_and_leave
description: "Protective stop, then automatic resume"
cell: ../config/cells/default.yaml
duration_s: 6.0
seed: 7
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: visitor
    height_m: 1.7
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 2.0, xy_m: [-0.8, 0.0], yaw_deg: 0}
      - {t_s: 3.0, xy_m: [-0.8, 0.0], yaw_deg: 180}
      - {t_s: 3.8, xy_m: [-2.4, 0.0], yaw_deg: 180}
expect:
  - {kind: no_moving_contact}
  - {kind: mode_is, from_s: 2.3, to_s: 3.0, mode: protective_stop}
  - {kind: resumes_within, after_s: 3.8, within_s: 1.2}
