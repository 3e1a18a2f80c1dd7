# The prismatic-revolute robot of the seed's Exercise 1 (../shared/seed/):
# joint 1 prismatic along the vertical z0 (d1 = q1), joint 2 revolute about z1 = y0,
# p_1 = [a1, 0, d1], link 2's centre of mass at distance l2 from joint 2:
# p_l2 = [a1 + l2 c2, 0, d1 - l2 s2].
# The seed gives symbols only; the numbers below are chosen for tests and demos:
# a1 = 0.30 m, link 2 length 0.60 m, l2 = 0.35 m, m1 = 8 kg, m2 = 3 kg,
# I2 = 0.12 kg m^2 about the axis parallel to z1 through the centre of mass.
name: seed_pr
source: "seed Exercise 1 structure; numeric values chosen for the project (see header)"
dh_convention: standard
joints:
  - name: d1
    type: prismatic
    a_m: 0.30
    alpha_deg: -90      # z1 = Rx(-90 deg) z0 = [0, 1, 0]
    d_m: 0.0
    theta_deg: 0
    limits: {position_min_m: 0.2, position_max_m: 1.5, velocity_max_m_per_s: 0.5,
             acceleration_max_m_per_s2: 2.0}
    link:
      name: carriage
      mass_kg: 8.0
      com_m: [0.0, 0.0, 0.0]       # at p_1 (the seed uses only its mass)
      inertia_kg_m2: [0.05, 0.05, 0.05, 0, 0, 0]
      capsules:
        - {a_m: [-0.30, 0.0, 0.0], b_m: [0.0, 0.0, 0.0], radius_m: 0.06}
  - name: theta2
    type: revolute
    a_m: 0.60
    alpha_deg: 0
    d_m: 0.0
    theta_deg: 0
    limits: {position_min_rad: -3.1416, position_max_rad: 3.1416, velocity_max_rad_per_s: 2.0,
             acceleration_max_rad_per_s2: 8.0}
    link:
      name: arm
      mass_kg: 3.0
      com_m: [-0.25, 0.0, 0.0]     # l2 = 0.35 m from joint 2 along x2 (frame 2 is at 0.60 m)
      # I2 about z2 (parallel to z1) = 0.12; about x2 small, about y2 = 0.12 as for a rod
      inertia_kg_m2: [0.002, 0.12, 0.12, 0, 0, 0]
      capsules:
        - {a_m: [-0.60, 0.0, 0.0], b_m: [0.0, 0.0, 0.0], radius_m: 0.05}
tool: {xyz_m: [0.0, 0.0, 0.0], rpy_deg: [0, 0, 0]}
payload_kg: 0.0
