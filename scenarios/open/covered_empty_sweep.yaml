# Open (issue 15, "The arm sweeps with nobody in the cell after start-up: task time within 5 %
# of the unmonitored nominal time"). The demo's swing of the UR5e (joint 1 from -1.2 to 1.2 rad
# and back in 4.0 s, no loop) in cells/covered.yaml (five cameras, 99.8 % of the volume seen,
# unseen space possibly occupied, the restart interlock on), nobody in the cell. The operator
# resets at 0.1 s (start-up: everything unseen is possibly occupied until then).
# Physics and the cell's numbers: the set is emptied by the reset and the next frame (within
# 1/30 s) shows the robot clear; after resume.hold_s (0.5 s) it moves, by 0.65 s; the scale's
# ramp (2 per second) costs 0.25 s of the trajectory; so a monitor that does not stop for the
# robot's shadow and has nobody to judge finishes by 0.65 + 4.0 + 0.25 = 4.9 s, plus 5 % of
# the 4.0 s of motion: 5.1 s.
# Fails today (2026-12-25): 5.73 s (the same cell with occluded_space: free: 5.16 s).
# - Before the restart interlock the robot was held from start-up at D = 0 for good: about
#   640 voxels of R within 0.8 m of the base, beside and under the links, that no camera sees
#   whole (docs/architecture.md, "A covered cell"). The reset clears them, and they stay clear
#   (seen free before the arm moves, unreachable since).
# - What slows it now: bands of R at the open walls (x = -1.6 and y = -1.6 m) that no camera's
#   latest frame saw, 0.85 to 1.0 m from the arm: a person may have just entered there. The
#   possibly occupied band is correct; cameras that see the walls' bands, or walls farther from
#   the robot, would let it run.
# Run: build/src/app/cobot-guard run scenarios/open/covered_empty_sweep.yaml --direct
name: covered_empty_sweep
description: "The UR5e's swing with nobody in a five-camera cell, unseen space possibly occupied"
cell: cells/covered.yaml
duration_s: 6.0
seed: 1
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 2.0, q: [1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
    - {t_s: 4.0, q: [-1.2, -1.2, 1.5, -1.9, -1.57, 0.0]}
resets: [0.1]
humans: []
expect:
  - {kind: task_finished, within_s: 5.1}
  - {kind: no_moving_contact}
