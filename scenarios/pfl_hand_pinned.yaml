# Issue 13 item 7: the hand of pfl_hand_reach.yaml held in the arm's path and kept there (the
# simulated hand does not yield): once the arm touches it, the contact no longer ends, so it is
# not transient, and ISO/TS 15066 allows only the quasi-static limits; the transient contact
# speed the law permits at D = 0 must not hold beyond the cell's transient duration
# (safety.clamping.transient_contact_max_s: 0.5 s). Physics: the arm first touches the hand at
# 2.56 s (the ground truth; the map's voxels, coarser and grown by Z_d, touch earlier), so by
# 2.56 + 0.5 s + a 2 ms step = 3.07 s the monitor must be in a protective stop, and it stays
# there while the hand stays (the contact never ends; it stops 2.5 cm into the unyielding
# hand). Before the rule the robot pressed on through the hand at its transient speed and
# finished its trip (4 cm into it: some 3000 N at the hand's 75 N/mm, where 140 N is the
# quasi-static limit). The touch itself is transient:
# within the hand's 1.32 m/s (pfl_hand_reach.yaml's derivation).
name: pfl_hand_pinned
description: "PFL with SSM: a hand held against the arm: stopped after the transient duration"
cell: ../config/cells/collaborative.yaml
duration_s: 14.0
seed: 11
sensor:
  labels: true
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
humans:
  - id: reacher
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-1.2, 0.0], yaw_deg: 0}
    reach:
      - {t_s: 0.0, target_m: [-0.55, 0.0, 1.25], hand: right}
expect:
  - {kind: contact_with, body_region: 10}
  - {kind: contact_speed_at_most, body_region: 10, speed_m_per_s: 1.32}
  - {kind: contact_speed_at_most, body_region: 9, speed_m_per_s: 1.13}
  - {kind: no_moving_contact, body_region: 1}
  - {kind: no_moving_contact, body_region: 2}
  - {kind: mode_is, from_s: 3.07, to_s: 14.0, mode: protective_stop}
