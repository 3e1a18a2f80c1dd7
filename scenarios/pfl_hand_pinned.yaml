# Issue 13 item 7: the hand of pfl_hand_reach.yaml held in the arm's path and kept there (the
# simulated hand does not yield). The law permits the hand's transient contact speed (1.32 m/s
# and more) on the way to it, but that speed is an impact's: driving on into a hand that cannot
# or does not move away presses it harder every millisecond (before, the arm went 4 cm into it,
# some 3000 N at its 75 N/mm, where 140 N is the quasi-static limit, and finished its trip).
# The map's touch is a protective stop, held while the hand stays. Physics: unchecked, the arm
# reaches the hand at 2.556 s (the ground truth of that run); scaled down (the torso behind the
# hand binds, and the law takes the reaction lag off its distance) it gets there later, and
# cannot pass it. So the robot comes to rest at some time after 2.556 s and, the hand never
# leaving, stays at rest to the end (robot_stopped_within over the rest of the run). No robot
# point may move at a contact.
name: pfl_hand_pinned
description: "PFL with SSM: a hand held in the path: the touch stops the robot"
cell: ../config/cells/collaborative_tracking.yaml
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
  - {kind: contact_speed_at_most, body_region: 10, speed_m_per_s: 1.32}
  - {kind: contact_speed_at_most, body_region: 9, speed_m_per_s: 1.13}
  - {kind: no_moving_contact, body_region: 1}
  - {kind: no_moving_contact, body_region: 2}
  - {kind: robot_stopped_within, after_s: 2.556, within_s: 11.4}
  - {kind: no_moving_contact}
