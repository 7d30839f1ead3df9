# The paper's model, faithful: one TimeGAN per class (kinegen.generators.timegan), its network from
# the `model` group, its training length from `train`, Lightning from `trainer`; lengths copied
# from the real set and the paper's threshold restores each profile's length.
name: timegan
model:
  _target_: kinegen.generators.timegan.generator.TimeGANGenerator
  _recursive_: false
  network: ${model}
  schedule: ${train}
  trainer: ${trainer}
  lengths: ${generation.lengths}
  threshold: ${generation.threshold}
