# stage=ablation ablation=fpca_detail_judged: what fpca's inner split reads its detail options
# against. Round 18 read, per people fold of the surrogate, W2-NC's samples against the fold's new
# people (cosine signs 0.61, sign windows 0.56, the source's own detail 0.51, the other people's
# real trials 0.53) and against the trials fitted (0.55, 0.57, 0.40): against the fitted half a
# coarse part near its source (reads low) and a detail that lost its kinks (reads high) cancel.
# `detail_judged_on: fitted_and_unseen` adds the other half of each person's trials, which the inner
# model never saw. Cross-fitted over the people folds; three training seeds; rows read on shared
# draws (a paired comparison; docs/evaluation.md round 18; about 40 minutes).
#   python run.py stage=ablation ablation=fpca_detail_judged data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_judged   # outputs go to outputs/ablation/fpca_detail_judged/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs, judged on the fitted half)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own or cosine signs, judged on the fitted and the unseen half": {model: fpca, settings: {new_detail_by: cosine, detail_judged_on: fitted_and_unseen}}
  "fpca, own, cosine signs or sign windows, judged on the fitted and the unseen half": {model: fpca, settings: {new_detail_by: auto, detail_judged_on: fitted_and_unseen}}
