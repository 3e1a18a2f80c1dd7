# A person runs at the swinging UR5e at 2.2 m/s (faster than ISO 13855's 1.6 m/s walking speed)
# and stops in its sweep (0.75 m from the base), in the cell that measures the human speed.
# Physics: the person ends inside the sweep, so the robot must be stopped before they arrive
# (they may then run into the stopped arm: no contact while the robot moves);
# the measured v_H (fitted speed + 2 standard errors, never below 0.8 m/s) must cover the true
# 2.2 m/s while they run, where the constant would have assumed 1.6 (test_scenario reads the
# v_H used from the timeline). stops_when_too_close: the scale is 0 whenever they are within
# 0.066 m of the arm (S_p at standstill from the cell's constants with the lowest v_H a
# measured speed may give: 0.8 m/s x (0.05 + 0.02) s + 0.01 m), whatever the fit says.
name: fast_approach_measured
description: "A runner at 2.2 m/s, human speed measured: stopped before contact"
cell: ../config/cells/tracking.yaml
duration_s: 4.0
seed: 6
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: runner
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.75, xy_m: [-0.75, 0.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
