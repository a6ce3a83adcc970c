# The paper's experiment (docs/method.md §2–§5): PSO-tuned sign-D ILC with PD feedback on the
# 3-DOF arm whose real links are 15 % heavier than the model, against the constant
# learning gain baseline. Run with `cargo run --release` (or `rodilc run experiments/paper.yaml`).
name: paper
robot: paper_arm
output: results/paper
seed: 1
trials: 50                # learning trials 1..50 after trial 0 (uff = 0)
duration: 5.0             # T [s]
dt: 0.001                 # control sample time [s], torque held in between
integrator: { method: rk4, substeps: 1 }
uncertainty:
  mass_scale: 1.15        # every link: mass and central inertia x 1.15, armature unchanged
trajectory:               # quintic, zero velocity and acceleration at both ends
  start: [0.0, 0.0, 0.0]
  goal: [1.5708, 0.7854, 0.5236]
feedback:
  kp: [10.0, 10.0, 10.0]
  kv: [6.3, 6.3, 6.3]
learning:
  law: sign_d             # uff^k = uff^{k-1} + M^k sgn(ed^{k-1})
error_bound: 0.008        # rad, per joint
divergence: { max_position: 100.0, max_velocity: 1000.0 }
pso:
  particles: 30
  iterations: 20
  inertia: 0.9
  c1: 1.9
  c2: 2.0
  topology: gbest
  lower: [0.0, 0.0, 0.0]
  upper: [1.0, 0.5, 0.3]
  w_u: 0.001              # J = w_u ||u^k - u^{k-1}||^2 + w_e ||e^k||^2 (+ w_max max|e|)
  w_e: 1.0
  w_max: 0.0
cases:
  - name: pso
    schedule: pso
  - name: constant
    schedule: constant
    gains: [0.05, 0.095, 0.06]
