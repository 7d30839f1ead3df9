# @package _global_
# The study's settings: 3-layer GRU, 28 units, batch 15, "2000 epochs".
# Read as 2000 mini-batch iterations per phase (train.unit=iterations): the reference code, which
# the paper's TimeGAN follows, has no epochs, only an iteration count per phase, and its ports
# name that count "epochs". train.unit=epochs gives the other reading (x ceil(N/15) iterations).
profile_name: paper
train:
  unit: iterations
  embedding: 2000
  supervised: 2000
  joint: 2000
  batch_size: 15
