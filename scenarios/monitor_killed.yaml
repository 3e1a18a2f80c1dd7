# The monitor dies mid-run. The robot must stop by itself: its plant drops the scaling when the
# monitor's liveliness ends (lease 4 heartbeats = 80 ms), at the latest 0.1 s after the last
# sample (the simulator's scaling timeout): the received scale is 0 within 0.15 s (0.1 s and
# a margin for the last sample's age). Then the robot brakes along its path, the time-scaling
# rate falling at max(2, a / v_tool,max) per second (runner: the cell's stopping model,
# a = 2.5 m/s^2). The sweep turns joint 1 by 2.4 rad in 2 s (1.2 rad/s) with the tool 0.645 m
# from its axis (T_base_tool at q = (0, -1.2, 1.5, -1.9, -1.57, 0): x -0.631, y -0.133):
# v_tool,max = 0.774 m/s, so the rate falls at 3.23 per second and the robot is at rest
# 1 / 3.23 = 0.31 s after the scaling is dropped: at the latest 0.1 + 0.31 = 0.41 s after the
# kill; robot_stopped_within checks the robot itself (every capsule end below 1 cm/s) by 0.42 s.
# (Here about 0.30 s: deleting the monitor's participant ends its DDS liveliness at once, which
# the plant sees, so it brakes from the kill on; the bound covers a monitor that hangs without a
# word. `run --direct` ends the monitor at the kill in the same way: the same timeline.)
name: monitor_killed
description: "kill_monitor at 2 s"
cell: ../config/cells/default.yaml
duration_s: 3.5
seed: 6
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: kill_monitor, duration_s: 0.0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.15}
  - {kind: robot_stopped_within, after_s: 2.0, within_s: 0.42}
  - {kind: scale_between, from_s: 2.2, to_s: 3.5, min: 0.0, max: 0.0}
