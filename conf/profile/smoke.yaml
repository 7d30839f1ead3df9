# @package _global_
# Seconds: for tests and for checking a set-up.
profile_name: smoke
train:
  unit: iterations
  embedding: 3
  supervised: 3
  joint: 2
  batch_size: 8
trainer:
  enable_progress_bar: false
  log_every_n_steps: 1
evaluation:
  classifier: {epochs: 1, batch_size: 16, min_steps: 5, folds: 2}
  scores: {repeats: 2, discriminator_steps: 3, predictor_steps: 3, batch_size: 16}
  tsne: {perplexity: 5, iterations: 100}
  battery: {repeats: 2, floor_draws: 3, centre_draws: 2, kernels: 84, rounds: 25, folds: 3, forest_trees: 10, power: {draws: 1}}
independent: {draws: 2, energy_resamples: 19, battery: {floor_draws: 3}}
robot:
  render: {fps: 5, shadows: false, reflections: false}  # a short clip that still shows the replay
  legibility: {per_class: 4}
budget:
  flow_steps: 20
