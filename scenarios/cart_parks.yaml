# A cart parks in view (issue 14): a rack trolley (0.6 x 0.5 x 1.3 m, not in the cell's static
# scene) is pushed in at 1 m/s and parked at (0.2, -0.85), in the arm's sweep (the sweep's
# q1 = 1.5 end puts the arm where the trolley stands); the person who pushed it walks away and
# is 2.3 m off from 5.7 s on.
# Not a blind sensor: the trolley is nearer than each camera's background (floor), which is
# allowed, so the monitor never enters a fault stop. An unknown object: its points are neither
# the robot's nor the static scene's, so they count as occupied, and SSM holds the robot off
# it as off a person: while the robot moves, its true distance to the trolley stays at or above
# S_p at standstill, v_H 2.0 m/s x (T_r 0.05 + stopping delay 0.02) + C 0 + Z_r 0.01 = 0.15 m
# (object_kept_clear, from the simulator's geometry). Checked the other way: with the trolley
# declared in the cell's scene (and `background: none`), the arm drives into it (distance 0).
name: cart_parks
description: "A cart not in the static scene parks beside the sweep; its pusher walks away"
cell: ../config/cells/default.yaml
duration_s: 9.0
seed: 5
robot:
  trajectory:
    - {t_s: 0.0, q: [1.5, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [2.9, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [1.5, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
objects:
  - id: cart
    size_m: [0.6, 0.5, 1.3]
    keyframes:
      - {t_s: 1.5, xy_m: [0.2, -3.4]}
      - {t_s: 3.9, xy_m: [0.2, -0.85]}
humans:
  - id: pusher
    height_m: 1.75
    keyframes:
      - {t_s: 1.5, xy_m: [0.2, -4.0], yaw_deg: 90}
      - {t_s: 3.9, xy_m: [0.2, -1.45], yaw_deg: 90}
      - {t_s: 4.2, xy_m: [0.2, -1.45], yaw_deg: -90}
      - {t_s: 5.7, xy_m: [0.2, -3.8], yaw_deg: -90}
expect:
  - {kind: mode_never, mode: fault_stop, from_s: 0.3, to_s: 9.0}
  - {kind: scale_between, min: 0.99, max: 1.0, from_s: 1.2, to_s: 2.8}
  - {kind: object_kept_clear, object: cart}
  - {kind: no_contact}
