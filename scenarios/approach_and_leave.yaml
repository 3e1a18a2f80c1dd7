# A person comes into the arm's sweep, stays 1 s, and walks away. Physics: no contact while the
# robot moves (they may touch it at rest), and the scale is 0 whenever they are within 0.15 m
# (stops_when_too_close: S_p at standstill from the cell's constants, see demo.yaml).
# Resume: they turn at 3.0 s and walk out at 2.0 m/s, passing 1.3 m from the base at 3.25 s.
# From there every pose of the arm's path (q1 in [-1.2, 1.2] rad, wherever it stopped) is at
# least 0.458 m from them (ground truth of the simulated cell, poses 0.02 rad apart; 0.358 m at
# 1.2 m). That is more than S_p at standstill (at most 2.0 m/s x (0.05 + 0.02 + a frame's age
# 0.033) s + Z 0.05 m = 0.256 m) + the reaction lag a new scale needs (2.0 m/s x
# reaction_time_s 0.05 = 0.1 m: the robot at rest starts only that long after the scale rises)
# + the 0.05 m resume margin + the map's error towards the robot (under a 0.04 m voxel, plus
# 0.005 m range noise): 0.451 m. So the separation is restored, as the monitor measures it,
# once a frame captured after 3.25 s arrives: within one frame period (0.033 s) plus the
# camera's latency (0.03 s, the simulated camera's), by 3.313 s. The 0.5 s hold follows; then
# the scale rises from 0 at 2 per second, non-zero (0.004) one robot step (2 ms) later: above 0
# by 3.815 s, before 3.85 s, with no reset.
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
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
  - {kind: resumes_within, after_s: 3.2, within_s: 0.65}
