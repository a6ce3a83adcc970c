# The paper's method on a new robot with four joints, the SCARA of robots/scara_rrpr.yaml
# (R R P R): the worked example of experiments/README.md. Every per-joint field is one
# value for all joints or left at its default, except the goal and the error bounds,
# which are in each joint's unit (rad, rad, m, rad).
name: scara4
robot: scara_rrpr
uncertainty: { mass_scale: 1.15 }     # every link 15 % heavier than the model
trajectory:
  goal: [0.8, -0.6, 0.1, 1.0]         # start: 0 for every joint (the default)
feedback: { kp: 10, kv: 6.3 }         # one value for every joint
error_bound: [0.008, 0.008, 0.003, 0.008]
pso:
  particles: 16
  iterations: 10
  upper: 0.5                          # the box [0, 0.5] for every joint
  # the quill's feed-forward must grow to carry the heavier links against gravity:
  # the paper's input-change weight (0.001) keeps the swarm's quill gains too small
  w_u: 0.00001
cases:
  - { name: pso, schedule: pso }
  - { name: constant, schedule: constant, gains: 0.05 }
