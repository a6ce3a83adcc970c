# The weight of the input change in the swarm's cost (docs/method.md §3, w_u), from
# none to a thousand times the paper's, five seeds each, both cases of paper.yaml
# (the constant-gain case does not depend on it: a control for the seeds' spread).
# Run with `rodilc study experiments/studies/cost-weights.yaml`; the tables are in
# docs/studies.md.
experiment: ../paper.yaml
axes:
  pso.w_u: [0.0, 0.001, 0.01, 0.1, 1.0]
seeds: { from: 1, to: 5 }
