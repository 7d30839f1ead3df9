# Conditional flow matching: ONE model for all classes, conditioned on the object's properties
# (every property of the scheme on [0, 1]; values between the levels allowed) and on the movement
# duration, drawn from a duration model given the properties. A 1-D convolutional U-Net with
# FiLM conditioning, classifier-free guidance, Euler or Heun ODE sampler.
name: flow
model:
  _target_: kinegen.generators.flow.generator.FlowGenerator
  grid: 64            # normalised time grid of the shapes
  channels: 24
  embed_dim: 64
  steps: ${budget.flow_steps}  # optimiser steps over all classes together (2000; quick: 1000)
  batch_size: 64
  lr: 2.0e-3
  p_uncond: 0.1       # condition dropped for classifier-free guidance
  sampler: ab2        # ab2 (Adams-Bashforth: second order at one network pass a step; ab3: third order, a Heun first step, round 22: 16 steps level with 32 Euler steps over 5 seeds, at half the sampling cost; ablation=steps_ab2) | euler (rounds 1-21) | heun (two network passes a step; same quality as Euler here: benchmarks/RESULTS.md); a progressive student (distil) is sampled by Euler, as it learnt
  sample_steps: 16    # steps of the sampler, or auto (choices below): 16 Adams-Bashforth steps (round 22; 1000 profiles about 0.7 s at 58 GFLOP/s); with Euler, 8 (the first design, 4x cheaper than 32) averages away the small reversals within a movement: told apart from its training people in 3 of 3 seeds on handovers and reach_size, 16 in 2 and 3 of 3, 32 (rounds 6-21) in 0 and 1 of 3 (ablation=steps, docs/evaluation.md rounds 6 and 22)
  guidance: 1.0       # 1 = conditional field only; > 1 pushes towards the properties; or auto (choices below)
  lengths: grid       # grid: a 64-point phase grid resampled to each drawn length | own: each trial at its own samples, masked (measured worse: docs/evaluation.md)
  durations: shrunk   # shrunk: shrunk smoothed bootstrap (spread kept) | kde: residual + kernel noise (widens the spread 4-7 %; the first design)
  ema: 0.995          # decay of an exponential moving average of the weights (0: off, the first design)
  persons: embedding  # embedding: a learnt embedding per training person (person dropout p_person) and the duration model's person draws | none: properties only (the first design)
  person_dim: 8       # size of a person's embedding
  p_person: 0.2       # share of training rows whose person is replaced by "none" (so the population is learnt too)
  choices:            # candidates where sample_steps or guidance is auto: a model fitted on half of every person's trials, judged on the other half (trial-level shape + native AUC); the cheapest within tolerance of the best
    sample_steps: [8, 16, 32]
    guidance: [1.0, 1.5]
    tolerance: 0.02   # AUC
  distil: none        # none: sample the fitted flow | reflow: its own samples' noise -> shape pairs teach a copy of it straight paths | progressive: a copy learns to do two of its Euler steps in one, halving until distil_sample_steps (kinegen.generators.flow.distil)
  distil_pairs: 8     # teacher samples (reflow) or trajectories (progressive) per training trial
  distil_steps: ${budget.flow_steps}  # optimiser steps of the student (progressive: of each halving's)
  distil_sample_steps: 8  # the student's Euler steps (progressive: the teacher's over a power of 2)
  distil_lr: null     # the students' learning rate (null: lr)
  coupling: independent  # independent: each shape with its own noise (the first design) | ot: minibatch optimal transport (straighter paths) | ot_within: the same within each property setting
