# Robustness of the paper's experiment (docs/method.md §5) to the model error and to
# the swarm's random numbers: the real links 0 %, 15 % and 30 % heavier than the
# model, ten seeds each, both cases of paper.yaml (PSO-tuned and constant gains).
# Run with `rodilc study experiments/studies/robustness.yaml`; the tables are in
# docs/studies.md.
experiment: ../paper.yaml
axes:
  uncertainty.mass_scale: [1.0, 1.15, 1.3]
seeds: { from: 1, to: 10 }
