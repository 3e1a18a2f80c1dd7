# A person walks head-on at the UR5e at 1.6 m/s (ISO 13855 walking speed) and stops 0.75 m from
# its base, inside the sweep, on the side the arm has just left; the arm then swings back
# towards them. Physics: their chest (0.16 m deep) reaches 0.59 m from the base, where the arm
# (0.65 m plus its capsule) passes at q1 = -1.2 rad, so without a stop the returning arm would
# hit them. They stand still once there, so nothing but the robot can close the gap: SSM must
# stop it short of them, with no contact at all (unlike demo.yaml, where the person keeps walking
# into an arm that has already stopped). The returning arm slows as the separation nears S_p and
# stops outside S_p at standstill (a protective stop from the check at the measured speed, which
# has no grace, as the walker's last frames arrive; before, it crept in): while it moves the
# law keeps the measured
# distance at or above S_p(0) >= 2.0 m/s x (0.05 + 0.02) s + Z_d 0.04 m + Z_r 0.01 m = 0.19 m;
# Z_d is the allowance for the measured distance exceeding the true one (pixels that miss the
# nearest surface, range noise), so the true separation stays at or above 0.19 - 0.04 = 0.15 m,
# and within 0.15 m the scale must be 0 (stops_when_too_close, see demo.yaml).
name: frontal_approach
description: "Head-on walk at 1.6 m/s into the sweep; the returning arm stops short"
cell: ../config/cells/default.yaml
duration_s: 10.0
seed: 12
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
      - {t_s: 0.0, xy_m: [-1.42, 2.18], yaw_deg: -57}
      - {t_s: 0.8, xy_m: [-1.42, 2.18], yaw_deg: -57}
      - {t_s: 1.97, xy_m: [-0.41, 0.63], yaw_deg: -57}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
  - {kind: min_separation_at_least, meters: 0.15}
