# Any recordings listed in a manifest CSV (path, subject, weight, carefulness, extras...).
# python run.py data=manifest data.manifest=/path/manifest.csv data.reader.units=m
defaults:
  - preprocessing: default

name: manifest
manifest: ???
processed: ${paths.outputs}/data/${data.name}/processed.npz
surrogate: null
properties:            # how the labels are written, on top of the built-in spellings (kinegen.data.labels)
  weight: {map: {}}    # e.g. {"light glass": 1, "heavy glass": 2}; levels 1 and 2
  careful: {map: {}}   # e.g. {empty: 0, "full of water": 1}; levels 0 and 1
reader:
  _target_: kinegen.data.readers.ManifestReader
  manifest: ${data.manifest}
  path_column: path
  subject_column: subject
  weight_column: weight
  careful_column: carefulness
  direction_column: null
  header: true          # false: columns below are 0-based indices
  time: time
  position: [x, y, z]   # or null and set velocity: [vx, vy, vz]
  velocity: null
  units: mm             # m | cm | mm (velocities: unit per second)
  label_maps: {weight: "${data.properties.weight.map}", careful: "${data.properties.careful.map}"}
  time_units: s         # s | ms | us | frames (a frame index; needs rate_hz)
  rate_hz: null         # frame rate; also reads a seconds column that turns out to be frame indices
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
