# A person walks slowly (0.5 m/s) towards the swinging UR5e and stands 1.2 m from its base, just
# outside the arm's sweep (0.65 m reach plus capsules; the chest is 0.16 m deep), with the human
# speed measured by tracking the points (cells/tracking.yaml): v_H = max(0.8 m/s floor, fitted speed + 2 standard errors).
# Physics: the person never enters the sweep, so no contact either way; the monitor must keep
# S_p with the v_H it uses. The same motion is in slow_approach_iso.yaml; test_scenario
# checks that measuring lets the robot run faster (higher mean scale) with the same safety.
name: slow_approach_measured
description: "A slow walker stops outside the sweep; human speed measured"
cell: ../config/cells/tracking.yaml
duration_s: 6.0
seed: 5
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
      - {t_s: 3.4, xy_m: [-1.2, 0.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
  - {kind: min_separation_at_least, meters: 0.2}
