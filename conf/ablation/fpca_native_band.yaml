# stage=ablation ablation=fpca_native_band: where the native-rate noise starts, and how much of the
# shape the density moves. ablation=fpca_native_noise left the surrogate within against new people
# in 3 of 3 seeds with `new_detail_by: native`, but a classifier on the 32-point shape features read
# the samples nearer the trials fitted than a real half of them in 1 of 3 (the shape below
# `noise_from_hz` is the source's own, and `coarse: 0.9` moves only 1-2 components). Rows: the
# band from 1.5 Hz (more of the fine shape drawn anew), and coarse 0.99 (more of it moved by the
# density's noise). Cross-fitted over the people folds; three training seeds; shared draws.
# Round 20 (13 min): 1.5 Hz +1.9 ± 0.5 / +0.5 ± 0.3, near-copies in 1 of 3; coarse 0.99 +1.7 ±
# 0.3 / +1.2 ± 1.1, within both ways in 3 of 3, but told apart from reach_size's new people in
# 1 of 3 (ablation=fpca_native_coarse): not shipped.
#   python run.py stage=ablation ablation=fpca_native_band data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_native_band   # outputs go to outputs/ablation/fpca_native_band/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, own or native-rate noise from 2 Hz (chosen per class)": {model: fpca, settings: {new_detail_by: native}}
  "fpca, own or native-rate noise from 1.5 Hz (chosen per class)": {model: fpca, settings: {new_detail_by: native, noise_from_hz: 1.5}}
  "fpca, own or native-rate noise from 2 Hz, coarse 0.99 (chosen per class)": {model: fpca, settings: {new_detail_by: native, coarse: 0.99}}
