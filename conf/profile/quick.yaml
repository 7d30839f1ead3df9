# @package _global_
# `make run`: the whole study in minutes on 2 CPU cores, every stage with a small budget.
# Deviations from the paper: far fewer TimeGAN iterations and a larger batch (per-step cost on CPU
# is mostly overhead, so a bigger batch learns more per second), and short classifier, post-hoc
# score and legibility budgets. The `paper` profile is the faithful comparison; numbers of this
# profile rank generators under equal small budgets, no more.
profile_name: quick
train:
  unit: iterations
  embedding: 300
  supervised: 300
  joint: 200
  batch_size: 32
budget:
  flow_steps: 1000
evaluation:
  classifier: {epochs: 3, min_steps: 50}
  scores: {repeats: 3, discriminator_steps: 200, predictor_steps: 200}
robot:
  render: {fps: 10, width: 320, height: 240}
  legibility: {per_class: 10}
