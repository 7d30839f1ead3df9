# Embedded default: simulated recordings in the public dataset's layout, read back through the
# same reader as real data (see kinegen.data.surrogate for what is simulated and calibrated).
defaults:
  - preprocessing: default

name: surrogate
root: ${paths.outputs}/data/surrogate/raw
processed: ${paths.outputs}/data/surrogate/processed.npz
scheme: ${scheme}     # the study's scheme (garello2021): the surrogate simulates its 2 x 2
surrogate:
  _target_: kinegen.data.surrogate.SurrogateRecordings
  seed: 0
  n_subjects: 16
  trial_seed: null    # null: people and trials from `seed` | k: the same people, their trials drawn afresh (new trials of the same people: benchmarks/verdict_calibration.py --fresh-trials)
reader:
  _target_: kinegen.data.readers.LastricoReader
  root: ${data.root}
  units: mm
preprocessing:        # the settings the surrogate was calibrated with (its occlusions are short)
  max_gap_s: 0.1
  fill: linear
on_bad_trial: error   # error | drop (dropped trials are counted and listed in the dataset info)
outliers: keep        # keep (paper) | drop trials beyond outlier_std of their class duration
outlier_std: 3.0
min_trials: 10        # a class with fewer trials is refused
