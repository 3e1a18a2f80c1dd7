# A person stands still 1.9 m from the base next to the moving robot. Physics: the tool stays
# within 0.7 m of the base, so the separation is at least 1.2 m minus the body's radius
# (about 1.05 m), while S_p at full speed is about 0.82 m: v_H = 1.6 m/s over T_r (0.05 s plus
# up to 0.05 s of map age) and T_s = 0.02 s + 0.72 m/s / 2.5 m/s^2 (the stop is the whole
# robot's, from the tool's 0.72 m/s), plus S_r, S_s (about 0.1 m at 0.4 m/s towards the person)
# and Z = 0.05 m; the law asks for the reaction lag on top, (ISO 13855's larger v_H 2.0 + the
# elbow's 0.77 m/s) x reaction_time_s 0.05 = 0.14 m (a new scale takes that long to act):
# 0.96 m. At 1.8 m the
# elbow's pass at 1.2 to 1.5 s (0.92 m measured through the voxels) had to slow a few per cent.
# The robot never needs to slow down once the start-up hold has passed.
name: standing_still
description: "A person stands next to the working robot"
cell: ../config/cells/default.yaml
duration_s: 4.0
seed: 10
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
  loop: true
humans:
  - id: bystander
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-1.9, 0.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_contact}
  - {kind: scale_between, from_s: 1.5, to_s: 4.0, min: 1.0, max: 1.0}
