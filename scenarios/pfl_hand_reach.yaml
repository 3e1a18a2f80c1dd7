# A person outside the sweep holds their right hand in the arm's path while the robot makes one
# round trip (4 s nominal), in the cell with PFL combined with SSM, labels on, and lowers it at
# 2.6 s. Physics: the hand allows transient contact up to v_rel,max = 280 N / sqrt(mu k) with
# mu < m_H = 0.6 kg and k = 75 N/mm, so at least 1.32 m/s, above what this slow sweep reaches:
# the robot need not keep S_p from the hand and may come right up to it (under pure SSM the
# same reach keeps it 0.3 m away and stopped: ssm_hand_reach.yaml). The permitted contact speed
# is an impact's, so the map's touch is a protective stop (issue 13 item 7's review): the robot
# must not drive on into the hand. (Since the law takes a new scale's reaction lag, the torso
# and head behind the hand slow the arm so much that it no longer reaches the hand before it is
# lowered: the map's voxels come within 0.07 m, none touches; pfl_hand_pinned.yaml, where the
# hand stays, shows the touch stop.) Once the hand is lowered the robot works on, slowed: the
# reacher's head allows no contact and keeps its own SSM constraint (every body region is judged
# at every link). Where the hand's voxels mix with the lower arm's
# (9), its limit applies: 320 N / sqrt(mu 40 N/mm), mu < 2 kg, at least 1.13 m/s. So the run
# must show: no robot point moving at a contact, none faster than the hand's or the lower arm's
# limit, and the robot moving again once the hand is down (scale above 0 from 3.3 s: 2.6 s +
# the 0.5 s of lowering, a frame, and less than the hold). The cell measures the human speed
# (cells/collaborative_tracking.yaml): the relative contact speed includes the human's, and
# under the ISO constants their 2.0 m/s at contact leaves the robot no contact speed at the
# hand; standing still the reacher is read at the 0.8 m/s floor, so the hand leaves the robot
# 1.32 - 0.8 m/s at least. After the hand is down the head's separation slows the arm as it
# passes (test_scenario checks the scale does not oscillate there), and the trip is finished.
# test_scenario compares it with ssm_hand_reach.yaml (scaled, not stopped for good; closer to
# the hand).
name: pfl_hand_reach
description: "PFL with SSM: contact with a hand at a permitted speed"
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
      - {t_s: 2.6, hand: right}
expect:
  - {kind: contact_speed_at_most, body_region: 10, speed_m_per_s: 1.32}
  - {kind: contact_speed_at_most, body_region: 9, speed_m_per_s: 1.13}
  - {kind: no_moving_contact, body_region: 1}
  - {kind: no_moving_contact, body_region: 2}
  - {kind: no_moving_contact}
  - {kind: scale_between, from_s: 3.3, to_s: 14.0, min: 0.0001, max: 1.0}
