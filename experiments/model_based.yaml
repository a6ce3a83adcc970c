# Model-based learning laws beside the paper's sign-D, one law per case, on the paper's arm
# and task (docs/method.md §3.13–§3.14). Each case's `learning:` block overrides the
# experiment's field by field; the gains of a model-based law are its step sizes β per
# joint (β = 1: the norm-optimal update itself). Run with
# `rodilc run experiments/model_based.yaml`.
name: model_based
robot: paper_arm
seed: 1
trials: 10
duration: 5.0
dt: 0.001
uncertainty: { mass_scale: 1.15 }
trajectory: { start: [0.0, 0.0, 0.0], goal: [1.5708, 0.7854, 0.5236] }
learning: { law: sign_d }
error_bound: 0.008
pso: { particles: 8, iterations: 4, lower: 0.0, upper: 1.2 }
cases:
  - { name: sign_d, schedule: constant, gains: [0.05, 0.095, 0.06] }
  - name: norm_optimal
    schedule: constant
    gains: 1.0
    learning: { law: norm_optimal, weights: { output: 1.0, input: 1.0e-8 } }
  - name: norm_optimal_pso
    schedule: pso
    learning: { law: norm_optimal, weights: { output: 1.0, input: 1.0e-8 } }
  - name: inverse
    schedule: constant
    gains: 0.5
    learning: { law: inverse }
  - name: gradient
    schedule: constant
    gains: 100.0
    learning: { law: gradient }
  - name: p_filtered
    schedule: constant
    gains: 0.5
    learning: { law: p, q_filter: { cutoff_hz: 5.0 }, lead: 1 }
