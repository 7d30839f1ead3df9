# Real recordings in the layout of the group's public dataset (PAPER.md):
#   <root>/<participant>/trial_XXX.csv  (ID, timestamp_yarp, mkrK_x/y/z/visibility, K = 1..15)
#   <root>/<participant>/trials.csv|xlsx (trial, weight, carefulness, direction, ...)
# python run.py data=lastrico data.root=/path/to/recordings
defaults:
  - preprocessing: default

name: lastrico
root: ???
processed: ${paths.outputs}/data/${data.name}/processed.npz
surrogate: null
scheme: ${scheme}      # the property scheme the labels are read with (conf/scheme/)
# How labels are written, on top of the scheme's spellings: {<property>: {map: {spelling: level}}},
# e.g. on the command line +data.properties.weight.map='{"light glass": 1, "heavy glass": 2}'.
properties: {}
reader:
  _target_: kinegen.data.readers.LastricoReader
  root: ${data.root}
  sheet: trials
  hand_markers: [1, 2, 3]
  time_column: timestamp_yarp
  units: mm
  properties: ${data.properties}
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
