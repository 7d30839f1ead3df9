# @package _global_
# A few minutes for all four classes on 2 CPU cores; profiles already class-shaped.
# Deviations from the paper: far fewer iterations and a larger batch (per-step cost on CPU is
# mostly overhead, so a bigger batch learns more per second).
profile_name: quick
train:
  unit: iterations
  embedding: 500
  supervised: 500
  joint: 300
  batch_size: 32
evaluation:
  classifier: {epochs: 5}
  scores: {discriminator_steps: 300, predictor_steps: 300}
