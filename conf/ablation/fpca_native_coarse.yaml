# stage=ablation ablation=fpca_native_coarse: the candidate default beside the shipped fpca on every
# dataset. On the surrogate (ablation=fpca_native_band) own-or-native-rate-noise detail with
# `coarse: 0.99` was the one row within both ways in 3 of 3 seeds; the real sets' detail belongs
# to the movement (their inner split keeps their own), and this reads what coarse 0.99 does there.
# Cross-fitted over the people folds; three training seeds; shared draws. The first row is the
# round-19 default (pinned to new_detail_by cosine). Round 20: handovers level (+0.4 ± 0.4 / +1.3
# ± 0.5, within 3 of 3); reach_size told apart from new people in 1 of 3 (native M +2.5; +1.8 ±
# 0.7 against +1.3 ± 0.2), training people +1.8 ± 0.2 against +1.2 ± 0.6. Not shipped.
#   python run.py stage=ablation ablation=fpca_native_coarse data=<surrogate|handovers|reach_size> profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_native_coarse   # outputs go to outputs/ablation/fpca_native_coarse/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs, coarse 0.9)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own or native-rate noise, coarse 0.99 (chosen per class)": {model: fpca, settings: {new_detail_by: native, coarse: 0.99}}
