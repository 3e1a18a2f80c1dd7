# The bundled secure cell: the default cell (cells/default.yaml: a UR5e on a table, two depth
# cameras from opposite sides) with DDS Security on (docs/security.md). Only the monitor's
# identity may publish the speed scaling and the status, only the operator's (and the
# simulated cell's) a reset, each camera's only its own cloud; a participant without a
# certificate of this keystore is not even discovered.
#
# The keystore is made on first use (security.create_if_missing, a warning): by serve, run or
# replay, in the runtime folder, one per DDS domain, with both CA keys beside it on this
# machine. That suits a demonstration and CI; on a plant, make the keystore with
# `cobot-guard security init` on another machine, copy only each machine's enclave to it, and
# name it here without create_if_missing.
name: secure
description: "The default cell with DDS Security: only the monitor may tell the robot how fast to go"
robot:
  model: ../robots/ur5e.yaml
  base_pose: {xyz_m: [0.0, 0.0, 0.8], rpy_deg: [0, 0, 0]}
sensors:
  - name: overhead
    pose: {xyz_m: [1.2, 0.0, 2.6], rpy_deg: [180, 30, 0]}
    resolution_px: [160, 120]
    fov_deg: [87, 58]
    rate_hz: 30
    range_min_m: 0.3
    range_max_m: 6.0
    range_noise_m: 0.005
    dropout: 0.01
    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}  # docs/architecture.md
  - name: opposite
    topic: /cameras/opposite/points
    pose: {xyz_m: [-1.2, 0.0, 2.6], rpy_deg: [180, 30, 180]}
    resolution_px: [160, 120]
    fov_deg: [87, 58]
    rate_hz: 30
    range_min_m: 0.3
    range_max_m: 6.0
    range_noise_m: 0.005
    dropout: 0.01
    background: {tolerance_m: 0.03, max_mismatch_fraction: 0.05}  # docs/architecture.md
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
  self_filter_margin_m: 0.03       # robot capsules grow by this before removing its points
  scene_margin_m: 0.03             # floor and boxes grow by this
  monitored_volume: {min_m: [-2.5, -2.5, 0.0], max_m: [2.5, 2.5, 2.5]}
  max_non_finite_fraction: 0.6     # more NaN than this: a blind sensor, not an empty room
  max_points: 400000               # 640 x 480 with margin; buffers are sized to it
  channel_tolerance_m: 0.01        # FCL and the direct channel must agree to this
  # Hidden space counts as free here. `occupied_behind_people` (with occlusion_depth_m: 0.4)
  # assumes a hand behind every body point; it triples the voxels: the per-joint-state cycle
  # then takes about 0.67 ms p99 (within its 1 ms budget since FCL searches below channel B's
  # bound), a cloud about 4 times as long, a lockstep scenario 2.5 times (bench/README.md).
  occluded_space: free
dds:
  domain: 0
  config: ../cyclonedds.xml
security:
  keystore: ${RUNTIME_DIR}/keystores/secure
  create_if_missing: true
