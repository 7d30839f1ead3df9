# Denoising diffusion on profile shapes: the flow's own kind (same contract, representation, U-Net,
# duration model and conditioning), v-prediction on a cosine schedule, deterministic DDIM sampling.
name: diffusion
model:
  _target_: kinegen.generators.diffusion.generator.DiffusionGenerator
  grid: 64
  channels: 24
  embed_dim: 64
  steps: ${budget.flow_steps}  # optimiser steps over all classes together (the flow's budget)
  batch_size: 64
  lr: 2.0e-3
  p_uncond: 0.1
  sample_steps: 10    # DDIM steps
  guidance: 1.0
  lengths: grid       # grid | own (see conf/generator/flow.yaml)
  durations: shrunk   # shrunk | kde
  ema: 0.995
  persons: none       # none: properties only (the first design) | embedding: a learnt embedding per training person (person dropout p_person) and a person intercept of the duration model
  person_dim: 8       # size of a person's embedding
  p_person: 0.2       # share of training rows whose person is replaced by "none" (so the population is learnt too)
