# Any recordings listed in a manifest CSV (path, subject, one column per property of the scheme, extras...).
# python run.py data=manifest data.manifest=/path/manifest.csv data.reader.units=m
defaults:
  - preprocessing: default

name: manifest
manifest: ???
processed: ${paths.outputs}/data/${data.name}/processed.npz
surrogate: null
scheme: ${scheme}      # the property scheme the labels are read with (conf/scheme/)
# How labels are written, on top of the scheme's spellings: {<property>: {map: {spelling: level}}},
# e.g. on the command line +data.properties.weight.map='{"light glass": 1, "heavy glass": 2}'.
properties: {}
reader:
  _target_: kinegen.data.readers.ManifestReader
  manifest: ${data.manifest}
  path_column: path
  subject_column: subject
  columns: {}           # property -> manifest column where not the scheme's (e.g. {weight: mass})
  direction_column: null
  header: true          # false: columns below are 0-based indices
  time: time
  position: [x, y, z]   # or null and set velocity: [vx, vy, vz]
  velocity: null
  units: mm             # m | cm | mm (velocities: unit per second)
  properties: ${data.properties}
  time_units: s         # s | ms | us | frames (a frame index; needs rate_hz)
  rate_hz: null         # frame rate; also reads a seconds column that turns out to be frame indices
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
