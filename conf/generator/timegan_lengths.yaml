# @package _global_
# TimeGAN with two named deviations from the reference: losses masked to each profile's own
# length (model.masked_losses) and lengths drawn from the class's smoothed length distribution
# (generation.lengths=empirical). Everything else as `timegan`.
generator:
  name: timegan_lengths
  model:
    _target_: kinegen.generators.timegan.generator.TimeGANGenerator
    _recursive_: false
    network: ${model}
    schedule: ${train}
    trainer: ${trainer}
    lengths: ${generation.lengths}
    threshold: ${generation.threshold}
model:
  masked_losses: true
generation:
  lengths: empirical
