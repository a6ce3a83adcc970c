# The learning laws side by side on the paper's arm and task (docs/learning-laws.md,
# docs/method.md §3.4, §3.13–§3.15): the paper's sign-D with its constant gains and
# PSO-tuned, a PD-type law with a zero-phase Q-filter, norm-optimal ILC with two
# weightings, gradient and inverse ILC, one law per case, with the paper's controller
# (feedback linearisation, the feed-forward in acceleration units). Every case is
# certified before its trial 1 (nominal, robust over `uncertainty.set`, and the
# simulated plant; docs/learning-laws.md, "Certificates"): at the paper's N = 5000 by
# iterations that end in about a second each, five per case. Run with
# `rodilc run experiments/laws.yaml`; the study
# `experiments/studies/laws.yaml` runs it on three robots and two controllers.
#
# The gains of this file are in acceleration units (rad/s² per trial): with feedback
# linearisation the nominal closed loop is the same PD double integrator for every
# robot (docs/method.md §4.10), so they fit any robot driven this way. For the torque
# loops the study scales each joint's gains by its nominal `a_N,ii(q_start)`.
name: laws
robot: paper_arm
seed: 1
trials: 50
duration: 5.0
dt: 0.001
uncertainty:
  mass_scale: 1.15                      # the simulated links are 15 % heavier (the paper)
  set: { mass_scale: [1.0, 1.3], grid: 3 }   # robust certificate: links 0, 15, 30 % heavier
trajectory: { goal: [1.5708, 0.7854, 0.5236] }
feedback: { kp: 10.0, kv: 6.3 }
learning: { law: sign_d }
certificates: auto
error_bound: 0.008
pso: { upper: [1.0, 0.5, 0.3] }         # the paper's swarm and box (docs/method.md §3.8)
cases:
  # the paper's law, uff += M sgn(ed), with its constant gains (§3.11)
  - { name: sign_d_constant, schedule: constant, gains: [0.05, 0.095, 0.06] }
  # the same law with M tuned by the swarm before every trial (§3.5)
  - { name: sign_d_pso, schedule: pso }
  # PD-type, uff += Γp e + M ed, at half the feedback gains (Γp = Kp/2, M = Kv/2),
  # the update low-passed (zero phase, 2 Hz) and led by one sample (§3.13.5)
  - name: pd_q_filter
    schedule: constant
    gains: 3.15
    learning: { law: pd, proportional: 5.0, q_filter: { cutoff_hz: 2.0 }, lead: 1 }
  # norm-optimal (Amann–Owens–Rogers), (GᵀQG + R) Δu = GᵀQ e on y = q + τ qd, β = 1:
  # R = 1e-6 σ_max(G)² (σ_max(G) ≈ 1/Kp = 0.1), nearly the inverse
  - name: norm_optimal_fast
    schedule: constant
    gains: 1.0
    learning: { law: norm_optimal, weights: { output: 1.0, input: 1.0e-8 } }
  # R = 0.01 σ_max(G)²: components of the error above about 2 Hz learn slowly
  - name: norm_optimal_cautious
    schedule: constant
    gains: 1.0
    learning: { law: norm_optimal, weights: { output: 1.0, input: 1.0e-4 } }
  # gradient, Δu = β Gᵀ e, β = 1/σ_max(G)² = 100
  - name: gradient
    schedule: constant
    gains: 100.0
    learning: { law: gradient }
  # inverse, Δu = β G⁻¹ e, β = 1
  - name: inverse
    schedule: constant
    gains: 1.0
    learning: { law: inverse }
