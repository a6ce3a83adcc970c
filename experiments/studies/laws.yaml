# The learning laws of experiments/laws.yaml on three robots × two controllers, six
# points, every case of the file in each (docs/learning-laws.md). Run with
# `rodilc study experiments/studies/laws.yaml` (results/studies/laws/). Every case of
# every point is certified before its trial 1 (docs/learning-laws.md, "Certificates").
#
# Controllers: the paper's (feedback linearisation, feed-forward in acceleration, the
# file's own) and `control.inner: pd_gravity` with torque injection (docs/method.md
# §3.12). With the torque loop every gain is in torque units, so each joint's is the
# file's acceleration-unit value scaled by that joint's nominal inertia
# s_i = a_N,ii(q) at the start q = 0 (`rodilc dynamics ROBOT --q 0,...` prints
# `mass_matrix`):
#
#   paper_arm              s = (1.7197, 1.7155, 1.0486)
#   paper_arm_no_armature  s = (0.7197, 0.7155, 0.0486)
#   puma560                s = (3.9691, 4.4566, 0.9387, 0.1924, 0.1713, 0.1941)
#
#   feedback.kp = 10 s, feedback.kv = 6.3 s (ω_n = √10 rad/s, ζ ≈ 1 as in the paper)
#   sign-D gains and the swarm's box: × s (the same acceleration step per trial)
#   PD-type: Γp = Kp/2, M = Kv/2 (× s through Kp, Kv)
#   norm-optimal R: ÷ s² (G scales like 1/s, so GᵀQG like 1/s²)
#   gradient β: × s² (β = 1/σ_max(G)², σ_max(G) ≈ 1/Kp)
#   norm-optimal and inverse with β = 1: unchanged (unit-free)
#
# All values are rounded to three significant digits. The PUMA 560 moves from 0 to the
# goal of docs/rerun.md, inside its joint limits; its constant sign-D gains and box
# are the paper's for joints 1–3 and 0.05 and 0.3 for the wrist.
experiment: ../laws.yaml
points:
  # the paper's controller
  - { robot: paper_arm }
  - { robot: paper_arm_no_armature }
  - robot: puma560
    trajectory.goal: [0.5, 0.4, -0.3, 0.3, 0.3, 0.3]
    pso.upper: [1.0, 0.5, 0.3, 0.3, 0.3, 0.3]
    cases.0.gains: [0.05, 0.095, 0.06, 0.05, 0.05, 0.05]
  # PD with the nominal gravity compensation, feed-forward in torque
  - robot: paper_arm
    control.inner: pd_gravity
    learning.injection: torque
    feedback.kp: [17.2, 17.2, 10.5]
    feedback.kv: [10.8, 10.8, 6.61]
    pso.upper: [1.72, 0.858, 0.315]
    cases.0.gains: [0.086, 0.163, 0.0629]
    cases.2.gains: [5.42, 5.4, 3.3]
    cases.2.learning.proportional: [8.6, 8.58, 5.24]
    cases.3.learning.weights.input: [3.38e-9, 3.4e-9, 9.09e-9]
    cases.4.learning.weights.input: [3.38e-5, 3.4e-5, 9.09e-5]
    cases.5.gains: [296.0, 294.0, 110.0]
  - robot: paper_arm_no_armature
    control.inner: pd_gravity
    learning.injection: torque
    feedback.kp: [7.2, 7.16, 0.486]
    feedback.kv: [4.53, 4.51, 0.306]
    pso.upper: [0.72, 0.358, 0.0146]
    cases.0.gains: [0.036, 0.068, 0.00292]
    cases.2.gains: [2.27, 2.25, 0.153]
    cases.2.learning.proportional: [3.6, 3.58, 0.243]
    cases.3.learning.weights.input: [1.93e-8, 1.95e-8, 4.23e-6]
    cases.4.learning.weights.input: [1.93e-4, 1.95e-4, 4.23e-2]
    cases.5.gains: [51.8, 51.2, 0.236]
  - robot: puma560
    control.inner: pd_gravity
    learning.injection: torque
    trajectory.goal: [0.5, 0.4, -0.3, 0.3, 0.3, 0.3]
    feedback.kp: [39.7, 44.6, 9.39, 1.92, 1.71, 1.94]
    feedback.kv: [25.0, 28.1, 5.91, 1.21, 1.08, 1.22]
    pso.upper: [3.97, 2.23, 0.282, 0.0577, 0.0514, 0.0582]
    cases.0.gains: [0.198, 0.423, 0.0563, 0.00962, 0.00857, 0.00971]
    cases.2.gains: [12.5, 14.0, 2.96, 0.606, 0.54, 0.611]
    cases.2.learning.proportional: [19.8, 22.3, 4.69, 0.962, 0.857, 0.97]
    cases.3.learning.weights.input: [6.35e-10, 5.03e-10, 1.13e-8, 2.7e-7, 3.41e-7, 2.65e-7]
    cases.4.learning.weights.input: [6.35e-6, 5.03e-6, 1.13e-4, 2.7e-3, 3.41e-3, 2.65e-3]
    cases.5.gains: [1580.0, 1990.0, 88.1, 3.7, 2.93, 3.77]
