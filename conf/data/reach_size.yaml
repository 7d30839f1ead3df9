# Embedded real recordings: 715 reach-grasp-move trials of 8 people towards cubes of three sizes
# (S < M < L), the right wrist from video (OpenPose), 2-D image pixels at about 60 Hz with
# irregular time stamps (data/public/reach_size/README.md: source, licence, citation).
# Labels are in the file names (P4_L_09.csv); the movement kept is the authors' reach-to-grasp
# (onset and end per file in RtG_onset_end.csv). Speeds are in px/s: no scale to metres is known.
# python run.py data=reach_size generator=flow
defaults:
  - preprocessing: default
  - override /scheme@_global_.scheme: size3

name: reach_size
outputs: outputs/reach_size  # this dataset's runs, apart from the study's (under the project root)
processed: ${paths.outputs}/data/${data.name}/processed.npz
surrogate: null
scheme: ${scheme}
properties: {}
reader:
  _target_: kinegen.data.readers.FolderReader
  root: ${paths.root}/data/public/reach_size/trials
  files: "*/*.csv"
  pattern: "{subject}_{size}_{trial}"
  time: Time
  position: [RWrist.x, RWrist.y]
  units: px
  scale_m: null        # metres per pixel, where known: speeds then in m/s
  confidence: RWrist.prob
  min_confidence: 0.0  # a wrist not detected has prob 0 (and position 0, 0)
  missing_value: 0
  events: {table: ../RtG_onset_end.csv, file: Movement, onset: RtG onset, end: RtG end}
  properties: ${data.properties}
preprocessing:
  fs: 60.0             # the video's rate: a reach lasts about 0.55 s (12 samples at the study's 22 Hz)
  segment: events      # the authors' reach-to-grasp; main: the largest movement of the recording
  time_rows: drop      # most files end on a repeated or broken time stamp
  max_speed: 5000.0    # px/s: faster jumps between detections are wrong detections
restore_threshold: 1.0 # px/s: TimeGAN's padded-length restoration (0.005 m/s in the study)
on_bad_trial: drop
outliers: keep
outlier_std: 3.0
min_trials: 10
