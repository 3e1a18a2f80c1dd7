# The standard's numbers a cell may not relax without a named deviation (safety.deviations,
# docs/formats.md). Compiled into cobot-guard at build time: a cell cannot point elsewhere.
# Source: ../shared/reference/iso_ts_15066.md, facts collected from public secondary sources
# that reproduce ISO 13855 (approach speeds) and ISO/TS 15066:2016 Annex A (Tables A.2, A.3;
# rows 4-10 agree in 2 sources; 1-3 and 11-12 give the force from 1 source).
# A body region is less safe than its row when its force is higher, or its effective mass or
# spring constant lower (each raises the permitted contact speed F / sqrt(mu k)); the head's
# rows permit no transient contact.
iso_13855:
  human_speed_m_per_s: 1.6        # walking
  human_speed_close_m_per_s: 2.0  # when the resulting distance is under close_distance_m
  close_distance_m: 0.5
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
