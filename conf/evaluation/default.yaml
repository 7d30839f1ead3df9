# The study's evaluation (kinegen.stages.evaluate); read by `python run.py stage=evaluate`.
classifier:            # the paper's: BiLSTM 64 units, two fully connected layers, softmax
  units: 64
  fc_units: 64
  lr: 1.0e-3           # not given by the paper: Adam's default
  batch_size: 32
  epochs: 20           # not given by the paper
  folds: 5             # paper: 5-fold cross-validation
  impl: auto           # auto (fused CPU kernels, cuDNN on GPU) | fused | stock: same mathematics
scores:                # TimeGAN's discriminative and predictive scores, 1-D variants
  repeats: 5
  units: 8
  lr: 1.0e-3
  batch_size: 128          # reference
  discriminator_steps: 2000  # reference
  predictor_steps: 5000      # reference
  test_fraction: 0.2
  impl: auto
tsne:
  perplexity: 30
