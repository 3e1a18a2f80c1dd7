# Issue 13 item 3. Before the plant changed joint velocities within its limits at waypoints,
# this scenario failed separation_kept by 0.014 m beyond Z_d; the instant reversal of joint 1
# (+3 to -3 rad/s in one 2 ms step) was part of it. Bundled now that it passes; but the law's
# own weakness it was written for remains: scenarios/open/folded_sweep.yaml, the same arm in
# one long sweep with no turn to slow it, fails by 0.080 m (the scale falls faster than the
# joint-limited robot follows; S_p(alpha v) assumes it already runs at alpha v). Here the
# walker arrives as the arm turns, where the plant slows it by itself.
# The UR5e folded (q2 = -0.5, q3 = 2.9, q5 = pi/2) turns joint 1 back and forth
# at 3 rad/s, and a person walks at 1.6 m/s (ISO 13855) straight at the elbow's sweep.
# Physics (the model's forward kinematics, `cobot-guard model config/robots/ur5e.yaml --q
# 0,-0.5,2.9,0,1.5708,0`): the elbow (link 2's frame) is 0.373 m from joint 1's axis and the
# tool 0.145 m, so at 3 rad/s the elbow moves at 1.12 m/s and the tool at 0.43 m/s. Stopping
# the tool at the cell's 2.5 m/s^2 would take 0.17 s, which joint 1 cannot deliver: from
# 3 rad/s at its 10 rad/s^2 it needs 0.30 s (the simulated robot brakes within its joint
# limits, after its 10 ms controller delay), and the elbow covers 0.17 m meanwhile. A monitor
# that took the tool's stopping time would keep 2.0 m/s x 0.13 s = 0.26 m too little; the law
# takes the slowest joint's braking time (Monitor.TheStopTakesAsLongAsTheSlowestJointNeeds).
# The walker stops 0.62 m from the base axis, beside the elbow's sweep (its capsule's outer
# edge turns 0.43 m from the axis), at the height of the elbow (1.17 m above the floor).
# separation_kept: while the arm moves, every robot-human capsule pair keeps S_p of the
# simulated robot's true stop (a frame, the camera's latency, the controller's delay and the
# joint-limited braking), less Z_d. stops_when_too_close: closer than S_p at standstill from the
# cell's constants (0.15 m, as in demo.yaml), the scale is 0 within two frames and a step.
name: folded_fast_turn
description: "UR5e folded, joint 1 at 3 rad/s: the elbow outruns the tool; a person walks at it"
cell: ../config/cells/default.yaml
duration_s: 4.0
seed: 31
robot:
  trajectory:
    - {t_s: 0.0, q: [-1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
    - {t_s: 1.0, q: [1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
    - {t_s: 2.0, q: [-1.5, -0.5, 2.9, 0.0, 1.5708, 0.0]}
  loop: true
humans:
  - id: walker
    height_m: 1.75
    keyframes:
      - {t_s: 0.0, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 0.8, xy_m: [-2.4, 0.0], yaw_deg: 0}
      - {t_s: 1.91, xy_m: [-0.62, 0.0], yaw_deg: 0}
expect:
  - {kind: separation_kept}
  - {kind: stops_when_too_close}
  - {kind: no_moving_contact}
