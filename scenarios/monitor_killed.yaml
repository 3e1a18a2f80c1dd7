# The monitor dies mid-run. The robot must stop by itself: its plant drops the scaling after
# 0.1 s without a fresh sample (the simulator's scaling timeout).
name: monitor_killed
description: "kill_monitor at 2 s"
cell: ../config/cells/default.yaml
duration_s: 3.5
seed: 6
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
faults:
  - {t_s: 2.0, kind: kill_monitor, duration_s: 0.0}
expect:
  - {kind: scale_between, from_s: 1.5, to_s: 1.95, min: 1.0, max: 1.0}
  - {kind: stopped_within, after_s: 2.0, within_s: 0.15}
  - {kind: scale_between, from_s: 2.2, to_s: 3.5, min: 0.0, max: 0.0}
