# Franka Emika Panda, modified (Craig) DH: each row gives a_{i-1}, alpha_{i-1}, d_i, theta_i.
# Sources:
# - DH table, joint position, velocity and acceleration limits: Franka Control Interface
#   documentation, "Robot and interface specifications".
# - Masses, centres of mass and inertia tensors (about the centre of mass, in the DH link
#   frames): C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
#   Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
#   Penalty-Based Optimization", IEEE RA-L 4(4), 2019.
# - The mechanical flange lies d = 0.107 m along z7 (Franka's flange frame); it is the tool
#   pose here, so T_base_flange is DH frame 7 and T_base_tool adds the 0.107 m.
# - Capsules: envelope estimates from the published outline, not from CAD.
name: panda
source: "Franka FCI documentation; dynamics from Gaz et al., RA-L 2019; capsules approximate"
dh_convention: modified
joints:
  - name: panda_joint1
    type: revolute
    a_m: 0
    alpha_deg: 0
    d_m: 0.333
    theta_deg: 0
    limits: {position_min_rad: -2.8973, position_max_rad: 2.8973, velocity_max_rad_per_s: 2.175,
             acceleration_max_rad_per_s2: 15}
    link:
      name: link1
      mass_kg: 4.970684
      com_m: [0.003875, 0.002081, -0.04762]
      inertia_kg_m2: [0.70337, 0.70661, 0.009117, -0.000139, 0.006772, 0.019169]
      capsules:
        - {a_m: [0, 0, -0.19], b_m: [0, 0, 0], radius_m: 0.08}
  - name: panda_joint2
    type: revolute
    a_m: 0
    alpha_deg: -90
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -1.7628, position_max_rad: 1.7628, velocity_max_rad_per_s: 2.175,
             acceleration_max_rad_per_s2: 7.5}
    link:
      name: link2
      mass_kg: 0.646926
      com_m: [-0.003141, -0.02872, 0.003495]
      inertia_kg_m2: [0.007962, 0.02811, 0.025995, -0.003925, 0.010254, 0.000704]
      capsules:
        - {a_m: [0, 0, -0.06], b_m: [0, -0.15, 0], radius_m: 0.08}
  - name: panda_joint3
    type: revolute
    a_m: 0
    alpha_deg: 90
    d_m: 0.316
    theta_deg: 0
    limits: {position_min_rad: -2.8973, position_max_rad: 2.8973, velocity_max_rad_per_s: 2.175,
             acceleration_max_rad_per_s2: 10}
    link:
      name: link3
      mass_kg: 3.228604
      com_m: [0.027518, 0.039252, -0.066502]
      inertia_kg_m2: [0.037242, 0.036155, 0.01083, -0.004761, -0.011396, -0.012805]
      capsules:
        - {a_m: [0, 0, -0.15], b_m: [0, 0, 0], radius_m: 0.07}
        - {a_m: [0, 0, 0], b_m: [0.0825, 0, 0], radius_m: 0.07}
  - name: panda_joint4
    type: revolute
    a_m: 0.0825
    alpha_deg: 90
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -3.0718, position_max_rad: -0.0698, velocity_max_rad_per_s: 2.175,
             acceleration_max_rad_per_s2: 12.5}
    link:
      name: link4
      mass_kg: 3.587895
      com_m: [-0.05317, 0.104419, 0.027454]
      inertia_kg_m2: [0.025853, 0.019552, 0.028323, 0.007796, -0.001332, 0.008641]
      capsules:
        - {a_m: [0, 0, 0], b_m: [-0.0825, 0.12, 0], radius_m: 0.07}
  - name: panda_joint5
    type: revolute
    a_m: -0.0825
    alpha_deg: -90
    d_m: 0.384
    theta_deg: 0
    limits: {position_min_rad: -2.8973, position_max_rad: 2.8973, velocity_max_rad_per_s: 2.61,
             acceleration_max_rad_per_s2: 15}
    link:
      name: link5
      mass_kg: 1.225946
      com_m: [-0.011953, 0.041065, -0.038437]
      inertia_kg_m2: [0.035549, 0.029474, 0.008627, -0.002117, -0.004037, 0.000229]
      capsules:
        - {a_m: [0, 0.06, -0.25], b_m: [0, 0, 0], radius_m: 0.065}
  - name: panda_joint6
    type: revolute
    a_m: 0
    alpha_deg: 90
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -0.0175, position_max_rad: 3.7525, velocity_max_rad_per_s: 2.61,
             acceleration_max_rad_per_s2: 20}
    link:
      name: link6
      mass_kg: 1.666555
      com_m: [0.060149, -0.014117, -0.010517]
      inertia_kg_m2: [0.001964, 0.004354, 0.005433, 0.000109, -0.001158, 0.000341]
      capsules:
        - {a_m: [0, 0, 0], b_m: [0.088, 0, 0], radius_m: 0.06}
  - name: panda_joint7
    type: revolute
    a_m: 0.088
    alpha_deg: 90
    d_m: 0
    theta_deg: 0
    limits: {position_min_rad: -2.8973, position_max_rad: 2.8973, velocity_max_rad_per_s: 2.61,
             acceleration_max_rad_per_s2: 20}
    link:
      name: link7
      mass_kg: 0.735522
      com_m: [0.010517, -0.004252, 0.061597]
      inertia_kg_m2: [0.012516, 0.010027, 0.004815, -0.000428, -0.001196, -0.000741]
      capsules:
        - {a_m: [0, 0, -0.03], b_m: [0, 0, 0.107], radius_m: 0.05}
tool: {xyz_m: [0.0, 0.0, 0.107], rpy_deg: [0, 0, 0]}
payload_kg: 0.0
