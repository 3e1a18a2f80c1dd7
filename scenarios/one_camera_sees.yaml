# A person only one camera sees (issue 14): a tall person (2.2 m) stands at the table's -x end,
# 0.4 m in front of the opposite camera's foot on the line from it to the table's -y corner; a
# walker (1.6 m) walks in from -y along that line's shadow and stands at (-0.2, -0.68), 0.2 m
# from the arm's sweep. The premise is checked on the simulator's own ray cast, not assumed:
# from 2.6 s on, no pixel of the opposite camera falls on the walker (hidden_from; on the way in
# up to 11 pixels of a frame do), while the overhead camera keeps at least 50 on them (seen_by).
# Physics and the cell's constants: S_p at standstill is 2.0 m/s x (T_r 0.05 + stopping delay
# 0.02 + a frame and the monitor's own latency, about 0.06 s) + Z_d 0.04 + Z_r 0.01 + the resume
# margin 0.05 = about 0.36 m. The walker stands 0.20 m from the robot: the robot must stop before
# contact and stay stopped while they stand there, which a map resting on the opposite camera
# alone could not hold. The tall person alone, 0.56 m or more from every robot point, is beyond
# that: the robot slows for them but is never in a protective stop before the walker comes.
name: one_camera_sees
description: "A walker hidden from one camera by a tall person; the other camera alone sees them"
cell: ../config/cells/default.yaml
duration_s: 5.0
seed: 3
robot:
  trajectory:
    - {t_s: 0.0, q: [1.5, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [2.9, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [1.5, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: blocker
    height_m: 2.2
    keyframes:
      - {t_s: 0.0, xy_m: [-0.8, -0.272], yaw_deg: 0}
  - id: walker
    height_m: 1.6
    keyframes:
      - {t_s: 0.0, xy_m: [-0.2, -2.6], yaw_deg: 90}
      - {t_s: 1.5, xy_m: [-0.2, -2.6], yaw_deg: 90}
      - {t_s: 2.6, xy_m: [-0.2, -0.68], yaw_deg: 90}
expect:
  - {kind: hidden_from, sensor: opposite, human: walker, from_s: 2.6, to_s: 5.0}
  - {kind: seen_by, sensor: overhead, human: walker, from_s: 2.6, to_s: 5.0, pixels: 50}
  - {kind: seen_by, sensor: opposite, human: blocker, from_s: 0.0, to_s: 5.0, pixels: 50}
  - {kind: mode_never, mode: protective_stop, from_s: 1.0, to_s: 2.3}
  - {kind: mode_is, mode: protective_stop, from_s: 2.8, to_s: 5.0}
  - {kind: no_moving_contact}
  - {kind: stops_when_too_close}
  - {kind: separation_kept}
