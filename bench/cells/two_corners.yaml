# The benchmarks' cell of unseen space possibly occupied with a realistic scene (issue 15,
# "Numbers"): scenarios/open/cells/covered.yaml with only its two diagonal corner cameras, each
# at 320 x 240. `check-config` reports 91.4 % of the monitored volume seen by some camera,
# 59.8 % by both: what stays unseen is the person's shadow, the table's, the arm's and bands
# at the open walls. bench/bench_pipeline.cpp (BM_TwoCamerasPerFrame/3) uses it.
name: two_corners
description: "UR5e on a 0.8 m table, two 320 x 240 depth cameras on diagonal corners, unseen space possibly occupied"
robot:
  model: ../../config/robots/ur5e.yaml
  base_pose: {xyz_m: [0.0, 0.0, 0.8], rpy_deg: [0, 0, 0]}
sensors:
  - name: corner_pp
    topic: /cameras/corner_pp/points
    pose: {xyz_m: [1.9, 1.9, 3.2], rpy_deg: [180, 50, 45]}
    resolution_px: [320, 240]
    fov_deg: [87, 58]
    rate_hz: 30
    range_min_m: 0.3
    range_max_m: 8.0
    range_noise_m: 0.005
    dropout: 0.01
    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}
  - name: corner_mm
    topic: /cameras/corner_mm/points
    pose: {xyz_m: [-1.9, -1.9, 3.2], rpy_deg: [180, 50, -135]}
    resolution_px: [320, 240]
    fov_deg: [87, 58]
    rate_hz: 30
    range_min_m: 0.3
    range_max_m: 8.0
    range_noise_m: 0.005
    dropout: 0.01
    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}
scene:
  floor_z_m: 0.0
  boxes:
    - {name: table, center_m: [0.0, 0.0, 0.4], size_m: [1.2, 0.8, 0.8]}
safety:
  collaboration: ssm        # ssm | ssm_pfl (PFL combined with SSM) | pfl (PFL alone)
  pfl_robot_mass: reflected # reflected (1 / u^T J B^-1 J^T u) | iso (M/2 + m_L)
  unlabelled_region: most_restrictive  # or {height_bands: [{below_m, region}, ...]}
  timeouts:
    joint_state_s: 0.05     # 25 periods of a 500 Hz driver (margin for a loaded 2-core host)
    human_points_s: 0.15    # between 4 and 5 frames of a 30 Hz camera
    clock_offset_max_s: 0.002  # publishers' clocks within 2 ms of the monitor's (one host, or PTP)
  resume:
    hold_s: 0.5             # separation restored this long before a protective stop ends
    margin_m: 0.05          # ... by this much beyond S_p at standstill (hysteresis)
  ssm:
    human_speed_source: iso_13855   # or measured (tracked points, with human_speed_tracking)
    human_speed_m_per_s: 1.6        # ISO 13855 walking speed
    human_speed_close_m_per_s: 2.0  # ISO 13855, when S_p < 0.5 m
    close_distance_m: 0.5
    human_speed_floor_m_per_s: 0.8  # lowest v_H a tracked (measured) speed may give
    reaction_time_s: 0.05           # T_r of sensor + robot controller, without the monitor
    intrusion_distance_m: 0.0       # C: reach over a 3-D sensed body is not beyond the points
    human_uncertainty_m: 0.04       # Z_d: sensor range noise and voxel size
    robot_uncertainty_m: 0.01       # Z_r: joint encoders and model
    max_tool_speed_m_per_s: 2.0     # the robot's tool speed limit: T_s at it when unmeasured
    stopping:
      model: constant_deceleration  # ISO 10218-1 Annex B data may replace this (model: table)
      deceleration_m_per_s2: 2.5
      delay_s: 0.02
  # ISO/TS 15066 Annex A, Tables A.2 and A.3, as collected in ../shared/reference/
  # iso_ts_15066.md (rows 4-10: 2 sources; 1-3, 11-12: force from 1 source).
  body_regions:
    - {id: 1, name: skull_forehead, quasi_static_force_n: 130, transient_force_n: not_permitted, effective_mass_kg: 4.4, spring_constant_n_per_mm: 150}
    - {id: 2, name: face, quasi_static_force_n: 65, transient_force_n: not_permitted, effective_mass_kg: 4.4, spring_constant_n_per_mm: 75}
    - {id: 3, name: neck, quasi_static_force_n: 150, transient_force_n: 300, effective_mass_kg: 1.2, spring_constant_n_per_mm: 50}
    - {id: 4, name: back_shoulders, quasi_static_force_n: 210, transient_force_n: 420, effective_mass_kg: 40, spring_constant_n_per_mm: 35}
    - {id: 5, name: chest, quasi_static_force_n: 140, transient_force_n: 280, effective_mass_kg: 40, spring_constant_n_per_mm: 25}
    - {id: 6, name: belly_abdomen, quasi_static_force_n: 110, transient_force_n: 220, effective_mass_kg: 40, spring_constant_n_per_mm: 10}
    - {id: 7, name: pelvis, quasi_static_force_n: 180, transient_force_n: 360, effective_mass_kg: 40, spring_constant_n_per_mm: 25}
    - {id: 8, name: upper_arm_elbow, quasi_static_force_n: 150, transient_force_n: 300, effective_mass_kg: 3, spring_constant_n_per_mm: 30}
    - {id: 9, name: lower_arm_wrist, quasi_static_force_n: 160, transient_force_n: 320, effective_mass_kg: 2, spring_constant_n_per_mm: 40}
    - {id: 10, name: hand_fingers, quasi_static_force_n: 140, transient_force_n: 280, effective_mass_kg: 0.6, spring_constant_n_per_mm: 75}
    - {id: 11, name: thigh_knee, quasi_static_force_n: 220, transient_force_n: 440, effective_mass_kg: 75, spring_constant_n_per_mm: 50}
    - {id: 12, name: lower_leg, quasi_static_force_n: 130, transient_force_n: 260, effective_mass_kg: 75, spring_constant_n_per_mm: 60}
perception:
  voxel_size_m: 0.04               # map resolution; a voxel counts as occupied whole
  self_filter_margin_m: 0.02       # robot capsules grow by this before removing its points
  scene_margin_m: 0.03             # floor and boxes grow by this (5 sigma of the range noise)
  monitored_volume: {min_m: [-1.6, -1.6, 0.0], max_m: [1.6, 1.6, 2.2]}
  max_non_finite_fraction: 0.6     # more NaN than this: a blind sensor, not an empty room
  max_points: 400000               # 640 x 480 with margin; buffers are sized to it
  channel_tolerance_m: 0.01        # FCL and the direct channel must agree to this
  # Space no camera sees is possibly occupied (docs/architecture.md, "Unseen space"); people
  # enter through the four walls; the smallest person the cell admits is 30 litres.
  occluded_space: possibly_occupied
  unseen: {open_faces: [x_min, x_max, y_min, y_max], min_person_volume_m3: 0.03, depth_margin_m: 0.03,
           reset_confirms_clear: true}
dds:
  domain: 0
  config: ../../config/cyclonedds.xml
