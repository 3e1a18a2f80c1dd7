# Open (issue 15, "The arm sweeps with nobody in the cell after start-up: task time within 5 %
# of the unmonitored nominal time"). The demo's swing of the UR5e (joint 1 from -1.2 to 1.2 rad
# and back in 4.0 s, no loop) in cells/covered.yaml (five cameras, 99.8 % of the volume seen,
# unseen space possibly occupied), nobody in the cell. Physics: nobody can be anywhere near the
# robot, and every voxel round it but 0.2 % of the volume (near the top corners) is in some
# camera's view; a monitor that does not stop for the robot's own shadow finishes by 4.2 s
# (4.0 s x 1.05).
# Fails today (2026-12-25): the robot is held from start-up at D = 0 (scale 0 throughout).
# What holds it, measured with a diagnostic dump of the set after 1 s:
# - about 600 voxels of R lie within 0.08 m of the arm's capsules (385 within 0.04 m), a shell
#   1 to 2 voxels thick round the links and a disc on the table round the base. Most of them are
#   in the line of sight of 2 to 4 cameras past the robot, but a voxel beside a link from a
#   camera's view has in its footprint (its bounding sphere, then the 3 x 3 pixel minimum)
#   pixels that graze the link, whose clearing depth ends where the ray leaves the link, short
#   of the voxel's far side. The pocket rule does not clear the shell: its part of D_1(R) holds
#   more than the 30 litres of the smallest person (about 0.04 m^3 of R alone).
# - about 12 500 voxels at the open walls (a band no camera's latest frame saw, correct: a
#   person may have entered since) and under the corner cameras; these are far from the robot.
# Run: build/src/app/cobot-guard run scenarios/open/covered_empty_sweep.yaml --direct
name: covered_empty_sweep
description: "The UR5e's swing with nobody in a five-camera cell, unseen space possibly occupied"
cell: cells/covered.yaml
duration_s: 4.5
seed: 1
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
humans: []
expect:
  - {kind: task_finished, within_s: 4.2}
  - {kind: no_moving_contact}
