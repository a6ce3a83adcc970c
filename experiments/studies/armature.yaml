# The paper's experiment (docs/method.md §5) on the arm with and without its armature
# (§2.2, §2.4: without it the 15 % mass error leaves an uncompensated acceleration of
# 24 and 71 times the desired one on joints 2 and 3), at 0 %, 15 % and 30 % model
# error, ten seeds each, both cases of paper.yaml (PSO-tuned and constant gains).
# 60 points. Run with `rodilc study experiments/studies/armature.yaml`; the tables are
# in docs/studies.md.
experiment: ../paper.yaml
axes:
  robot: [paper_arm, paper_arm_no_armature]
  uncertainty.mass_scale: [1.0, 1.15, 1.3]
seeds: { from: 1, to: 10 }
