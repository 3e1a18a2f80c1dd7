# During hand guiding the enabling device goes silent (its driver hangs) at t = 1.6 s, its last
# message "pressed". An enable older than hand_guiding.timeouts.enable_s (0.1 s) counts as
# released: the guided motion must stop by 0.1 s after the last message (sent at most 10 ms
# before the fault) plus 3 robot periods, so within 0.12 s, and not early: guiding goes on until
# at least 1.67 s (the last message is at most 10 ms old at 1.6 s). Without a fresh enable the
# operator's hand is a person touching the robot again: protective stop.
name: hand_guiding_stale_enable
description: "The enabling device goes silent during guiding: stop after its timeout"
cell: ../config/cells/hand_guiding.yaml
duration_s: 2.4
seed: 25
robot:
  trajectory:
    - {t_s: 0.0, q: [0.0, 0.1, 0.0, -2.0, 0.0, 2.1, 0.785]}
humans:
  - id: operator
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [1.25, 0.0], yaw_deg: 180}
hand_guiding:
  operator: operator
  hand: right
  position_loop_bandwidth_hz: 30
  force_noise_n: 0.05
  enable:
    - {t_s: 0.2, pressed: true}
  push:
    - {t_s: 1.2, force_n: [-10.0, 0.0, 0.0]}
faults:
  - {t_s: 1.6, kind: drop_enable, duration_s: 0.8}
expect:
  - {kind: mode_is, from_s: 1.1, to_s: 1.67, mode: hand_guiding}
  - {kind: guiding_stops_within, after_s: 1.6, within_s: 0.12}
  - {kind: mode_is, from_s: 1.9, to_s: 2.35, mode: protective_stop}
