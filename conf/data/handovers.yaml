# Embedded real recordings: 1109 human-to-human handovers of a 0.8 kg baton by 12 pairs, the
# giver's right hand at 24 Hz, in metres (data/public/handovers/README.md: source, licence, citation).
# One object, one condition: the `none` scheme (one class, `all`; fidelity only, no task).
# python run.py data=handovers generator=flow
defaults:
  - preprocessing: default
  - override /scheme@_global_.scheme: none

name: handovers
outputs: outputs/handovers   # this dataset's runs, apart from the study's (under the project root)
processed: ${paths.outputs}/data/${data.name}/processed.npz
surrogate: null
scheme: ${scheme}
properties: {}
reader:
  _target_: kinegen.data.readers.ManifestReader
  manifest: ${paths.root}/data/public/handovers/manifest.csv
  subject_column: pair   # the giver-taker pair is the unit held out
  time: time
  position: [x_giver_RHand, y_giver_RHand, z_giver_RHand]
  units: m
  properties: ${data.properties}
preprocessing:
  fs: 24.0             # the recordings' own rate (the study's 22 Hz would resample them)
  hold_tail: trim      # every trial is padded to 80 rows by holding the last position
restore_threshold: 0.005  # m/s: TimeGAN's padded-length restoration (the paper's)
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
