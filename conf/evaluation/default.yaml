# The study's evaluation (kinegen.stages.evaluate); read by `python run.py stage=evaluate`.
# Held-out real test set (kinegen.evaluation.holdout): whole subjects no generator or classifier
# trains on. subject (default) | none (the paper's protocol: the generator saw the test set).
holdout: subject
holdout_fraction: 0.2  # of the subjects, the same ones in every class
holdout_min_subjects: 2
holdout_seed: 0
people_folds: 5        # cross-fitting over people (stage=crossfit, the battery's new-people way): fold 0 is the held-out split, the training people spread over the other folds; 1: the held-out split only
stale: error           # a synthetic set trained on other data or another split: error (refused) | warn (scored, with a warning)
generators: all        # all (every generator under outputs/train/<profile>/) | a list of names
order: [timegan, timegan_lengths, minjerk, promp, fpca, flow, diffusion]  # the report's row order; others after, by name
classifier:            # the paper's: BiLSTM 64 units, two fully connected layers, softmax
  units: 64
  fc_units: 64
  lr: 1.0e-3           # not given by the paper: Adam's default
  batch_size: 32
  epochs: 20           # not given by the paper; epochs of each task's own training set
  min_steps: 100       # at least this many optimiser steps per classifier (small data sets)
  balanced: true       # class-balanced training sets (minority oversampled); not in the paper
  folds: 5             # paper: 5-fold cross-validation
  folds_by: subject    # subject (StratifiedGroupKFold on real data) | trial (paper: StratifiedKFold)
  impl: auto           # auto (fused CPU kernels, cuDNN on GPU) | fused | stock: same mathematics
two_sample:            # real vs synthetic two-sample tests (kinegen.evaluation.two_sample)
  grid: 32             # time-normalised shape: points per profile
  folds: 5
  dtw_max: 150         # profiles per side in the 1-NN DTW test (subsampled beyond)
battery:               # the verdict (kinegen.evaluation.battery): several two-sample tests, each beside a floor drawn from real people, both ways
  tests: [shape, native, sequence, dtw, energy, spread, coverage, precision]  # classifiers: 0.5 cannot be told apart, 1 separable; energy: energy distance of the standardised DCT + native-rate features, 0 = alike (no classifier, no folds; since round 13); spread: |log SD ratio| of durations, 0 = same; coverage / precision: 1 - coverage / 1 - precision of the real trials by the other set (k-NN balls)
  modes: [new_people, fitted]  # new_people: cross-fitted over people, folds grouped by person | fitted: the training people, trial-level folds | fitted_grouped: the training people, person-grouped folds (what holds across them)
  repeats: 5           # draws per generator, class and way (mean with a bootstrap 95 % interval of it)
  synthetic_draws: disjoint  # disjoint: each repeat reads rows of its own of the synthetic set (it must hold repeats x what a draw reads: the cross-fits and the ablation draw so; a smaller set, as the trained one on the board's training-people way, falls back and is said so) | overlapping: every repeat subsamples the one set (the first design: its interval blind to the generator's own sampling; round 21)
  floor_draws: 30      # real-vs-real draws per class and way (the floor's mean, SD and range); 10 until round 11, whose per-cell range flagged new trials of the same people in up to 1 of 3 splits
  floor_range: draws   # how the range is read from the draws: draws (the central 95 % of the draws, per cell) | familywise (a t prediction interval of one new real draw at alpha / the way's judgements: new trials of the same people fail none with probability ~1 - alpha; less power: docs/evaluation.md round 11)
  alpha: 0.05          # familywise: the chance that new trials of the same people are told apart or flagged on some cell of a way
  new_people_floor: centred  # centred: the new-people floor's draws moved, per people fold and test, to the mean of all the other people against the fold's (a generator fitted on all of them reads there; since round 13) | halves: a random half of the other people against the fold's (the first design: the spread holds which people were the others, the mean is lenient: fewer people sit farther from new ones)
  centre_draws: 10     # centred: draws of all the other people against each fold's people that set the mean
  fitted_floor: halves # the training-people floor: halves (two random halves of the training trials) | fresh (a simulator's new trials of the training people against the training trials, read as a generator's samples are; simulated data only) | auto (fresh on simulated data, halves on recordings)
  fresh_trial_seeds: [1, 2, 3]  # fresh: the simulator's trial seeds (data.surrogate.trial_seed) whose new trials are pooled (benchmarks/verdict_calibration.py --fresh-trials should use others)
  max_per_side: 150    # rows per side at most; below it both sides are matched to the smaller one
  folds: 5             # at most; grouped ways keep each subject's trials together, as many as the side with the fewest subjects allows
  grid: ${..two_sample.grid}
  rounds: 100          # gradient-boosting rounds of the feature tests (leaf size set by the rows: two_sample.min_leaf)
  kernels: 2000        # MiniRocket kernels (the raw-sequence test)
  jobs: auto           # worker processes for its draws (auto: one per core, at most 4; 1 where threads=1, as in a parallel sweep); the numbers do not depend on it
  nearest_k: 5         # neighbours that set each real trial's ball in the coverage and precision tests (prdc's k)
  streams: generator   # what each generator's draws are seeded by: generator (its own stream; the board) | shared (one for all: the same subsample indices and real draws for every generator, a paired comparison; stage=ablation always reads its rows so)
  forest_trees: 100    # trees of the forest_dct / forest_native tests (stage=independent's second battery; not in `tests` here)
  dtw_window: 0.1      # Sakoe-Chiba band as a fraction of the longest profile; null: unconstrained
  power:               # known differences the battery must detect at the held-out size, else "too small to judge"
    stretch: 0.1       # durations stretched 10 % (same distance)
    jerk_noise: 0.02   # white noise of 2 % of the peak added to every sample
    draws: 3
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
  iterations: 500      # openTSNE's optimisation iterations after its 250 of early exaggeration (fewer: fewer of those too, a quick look)
