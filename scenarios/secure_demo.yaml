# The demo (scenarios/demo.yaml) in the secure cell: every DDS participant of the run (the
# monitor, the simulated cell) authenticated, each topic encrypted; its derivation is the
# demo's, and test_security checks that the timeline is the demo's to the bit.
#
# The bundled demo: a person walks straight at the robot at 1.6 m/s (ISO 13855 walking speed)
# and stops where the arm sweeps. Physics: the person ends inside the arm's sweep (0.75 m
# from the base; the arm reaches 0.65 m plus its capsule radius, the chest is 0.16 m deep), so
# without a stop the robot would hit them; a correct monitor stops it first. Where the arm
# comes to rest depends on when it stops, so the person may then walk into the stopped arm:
# the promise of SSM, checked here, is that no contact happens while the robot moves.
# stops_when_too_close: whenever the walker is closer than 0.15 m to the arm (S_p at standstill
# from the cell's constants alone: v_H 2.0 m/s x (T_r 0.05 s + stopping delay 0.02 s) + Z_r
# 0.01 m; without Z_d and the monitor's latency, so a correct monitor's S_p is larger), the scale
# is 0 within two camera frames and a robot step (0.069 s). When the stop comes depends on where
# the slowed arm is as the walker arrives (at q1 = 1.2 rad the arm is 0.51 m from where they
# stand, at q1 = -0.2 rad it is in them), so no fixed stop time is asserted: these two
# expectations hold for every arm position.
name: secure_demo
description: "The demo with DDS Security on (cells/secure.yaml): the same outcome as without"
cell: ../config/cells/secure.yaml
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
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
