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
properties:            # how the labels are written, on top of the built-in spellings (kinegen.data.labels)
  weight: {map: {}}    # e.g. {"light glass": 1, "heavy glass": 2}; levels 1 and 2
  careful: {map: {}}   # e.g. {empty: 0, "full of water": 1}; levels 0 and 1
reader:
  _target_: kinegen.data.readers.LastricoReader
  root: ${data.root}
  sheet: trials
  hand_markers: [1, 2, 3]
  time_column: timestamp_yarp
  units: mm
  label_maps: {weight: "${data.properties.weight.map}", careful: "${data.properties.careful.map}"}
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
