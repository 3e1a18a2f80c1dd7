# A person outside the sweep holds their right hand in the arm's path while the robot makes one
# round trip (4 s nominal), in the cell with PFL combined with SSM, labels on, and lowers it
# 0.05 s after the arm touches it (from 2.6 s; the touch is at 2.56 s), as a touched hand does:
# a transient contact. Physics: the hand allows transient contact up to v_rel,max = 280 N /
# sqrt(mu k) with mu < m_H = 0.6 kg and k = 75 N/mm, so at least 1.32 m/s, above what this slow
# sweep reaches: the robot may keep going and touch the hand, never faster than 1.32 m/s, and
# finish its trip, though slower than nominal (4 s): the reacher's head stays about 0.8 m from
# the sweeping arm and allows no contact, so it keeps its own SSM constraint (every body region
# is judged at every link: the head, and the lower and upper arm behind the hand, with their own
# limits). Where the hand's voxels mix with the lower arm's (9), its limit applies: 320 N /
# sqrt(mu 40 N/mm), mu < 2 kg, at least 1.13 m/s. The contact, as the map sees it (its voxels
# touch the arm from 2.24 s), ends within the cell's 0.5 s of transient contact
# (safety.clamping.transient_contact_max_s): the hand is a voxel clear of the arm by 2.77 s, and
# 0 again only after the arm has passed. A hand that stays is pinned: pfl_hand_pinned.yaml.
# (Under pure SSM the same reach stops it: ssm_hand_reach.yaml; test_scenario compares the two
# task times.) So the run must show all of it: the hand is touched (region 10), never faster
# than its limit, the head and the face (1, 2) are never touched by a moving robot, and the trip
# finishes within the 14 s run (nominal 4 s; the scale's rise limit and the head's SSM
# constraint slow it: with the camera's 30 ms latency in T_r, about 11 s).
name: pfl_hand_reach
description: "PFL with SSM: contact with a hand at a permitted speed"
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
      - {t_s: 2.6, hand: right}
expect:
  - {kind: contact_with, body_region: 10}
  - {kind: contact_speed_at_most, body_region: 10, speed_m_per_s: 1.32}
  - {kind: contact_speed_at_most, body_region: 9, speed_m_per_s: 1.13}
  - {kind: no_moving_contact, body_region: 1}
  - {kind: no_moving_contact, body_region: 2}
  - {kind: task_finished}
