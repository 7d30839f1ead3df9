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
  sample_steps: 10    # DDIM steps, or auto (choices below)
  guidance: 1.0       # or auto (choices below)
  lengths: grid       # grid | own (see conf/generator/flow.yaml)
  durations: shrunk   # shrunk | kde
  ema: 0.995
  persons: embedding  # embedding: a learnt embedding per training person (person dropout p_person) and the duration model's person draws | none: properties only (the first design)
  person_dim: 8       # size of a person's embedding
  p_person: 0.2       # share of training rows whose person is replaced by "none" (so the population is learnt too)
  choices:            # candidates where sample_steps or guidance is auto: a model fitted on half of every person's trials, judged on the other half (trial-level shape + native AUC); the cheapest within tolerance of the best
    sample_steps: [6, 10, 16]
    guidance: [1.0, 1.5]
    tolerance: 0.02   # AUC
