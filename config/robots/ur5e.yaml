# Universal Robots UR5e, standard DH.
# Sources:
# - DH table, link masses and centres of mass (in the DH link frames): Universal Robots,
#   "DH parameters for calculations of kinematics and dynamics" (public support article).
# - Joint limits: UR5e technical specifications (+-360 deg, 180 deg/s); the elbow is held to
#   +-180 deg as in ur_description's joint_limits.yaml (self-collision).
#   UR does not publish joint acceleration limits; 10 rad/s^2 is a planning value of ours.
# - Inertia tensors: UR publishes none in the DH frames; the diagonal values below are the
#   cylinder approximations of ur_description (physical_parameters.yaml), re-assigned to the
#   DH axes by the link's long axis. Treat them as approximate.
# - Capsules: envelope estimates from the published outline drawing, not from CAD; the
#   perception pipeline pads them by a configured margin.
name: ur5e
source: "Universal Robots DH article and UR5e data sheet; inertias and capsules approximate"
dh_convention: standard
joints:
  - name: shoulder_pan_joint
    type: revolute
    a_m: 0
    alpha_deg: 90
    d_m: 0.1625
    theta_deg: 0
    limits: {position_min_rad: -6.2832, position_max_rad: 6.2832, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: shoulder
      mass_kg: 3.761
      com_m: [0, -0.02561, 0.00193]
      inertia_kg_m2: [0.0102675, 0.0072, 0.0102675, 0, 0, 0]
      capsules:
        - {a_m: [0, -0.09, 0], b_m: [0, 0.05, 0], radius_m: 0.075}
  - name: shoulder_lift_joint
    type: revolute
    a_m: -0.425
    alpha_deg: 0
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -6.2832, position_max_rad: 6.2832, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: upper_arm
      mass_kg: 8.058
      com_m: [0.2125, 0, 0.11336]
      inertia_kg_m2: [0.0151074, 0.133886, 0.133886, 0, 0, 0]
      capsules:
        - {a_m: [0.425, 0, 0.138], b_m: [0, 0, 0.138], radius_m: 0.06}
        - {a_m: [0.425, 0, 0.0], b_m: [0.425, 0, 0.138], radius_m: 0.075}
  - name: elbow_joint
    type: revolute
    a_m: -0.3922
    alpha_deg: 0
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -3.1416, position_max_rad: 3.1416, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: forearm
      mass_kg: 2.846
      com_m: [0.15, 0, 0.0265]
      inertia_kg_m2: [0.004095, 0.0311796, 0.0311796, 0, 0, 0]
      capsules:
        - {a_m: [0.3922, 0, 0.02], b_m: [0, 0, 0.02], radius_m: 0.05}
  - name: wrist_1_joint
    type: revolute
    a_m: 0
    alpha_deg: 90
    d_m: 0.1333
    theta_deg: 0
    limits: {position_min_rad: -6.2832, position_max_rad: 6.2832, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: wrist_1
      mass_kg: 1.37
      com_m: [0, -0.0018, 0.01634]
      inertia_kg_m2: [0.0025599, 0.0025599, 0.0021942, 0, 0, 0]
      capsules:
        - {a_m: [0, 0, -0.05], b_m: [0, 0, 0.05], radius_m: 0.045}
  - name: wrist_2_joint
    type: revolute
    a_m: 0
    alpha_deg: -90
    d_m: 0.0997
    theta_deg: 0
    limits: {position_min_rad: -6.2832, position_max_rad: 6.2832, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: wrist_2
      mass_kg: 1.3
      com_m: [0, 0.0018, 0.01634]
      inertia_kg_m2: [0.0025599, 0.0025599, 0.0021942, 0, 0, 0]
      capsules:
        - {a_m: [0, 0, -0.05], b_m: [0, 0, 0.05], radius_m: 0.045}
  - name: wrist_3_joint
    type: revolute
    a_m: 0
    alpha_deg: 0
    d_m: 0.0996
    theta_deg: 0
    limits: {position_min_rad: -6.2832, position_max_rad: 6.2832, velocity_max_rad_per_s: 3.1416,
             acceleration_max_rad_per_s2: 10.0}
    link:
      name: wrist_3
      mass_kg: 0.365
      com_m: [0, 0, -0.001159]
      inertia_kg_m2: [9.19e-05, 9.19e-05, 0.0001406, 0, 0, 0]
      capsules:
        - {a_m: [0, 0, -0.04], b_m: [0, 0, 0.0], radius_m: 0.04}
tool: {xyz_m: [0.0, 0.0, 0.0], rpy_deg: [0, 0, 0]}
payload_kg: 0.0
