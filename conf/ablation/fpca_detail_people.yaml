# stage=ablation ablation=fpca_detail_people: fpca's detail options judged on an inner split by
# people. Round 18's scripts read the source's own detail at the floor against new people and as
# near-copies against the trials fitted, cosine signs nearer for the careful classes and sign
# windows for the not-careful ones (against each people fold's new people), and the paired rerun
# of fpca_sign_windows read a per-class mix of its rows (windows where not careful, cosine signs
# where careful) within in 3 of 3 seeds, a mix no rule on the training part chose.
# `detail_judged_on: fitted_and_new_people` fits the inner model on half of the people and reads
# each option against the trials fitted (from 0.5) and against the other people (from what the
# fitted people's own trials read against them). Cross-fitted over the people folds; three
# training seeds; rows read on shared draws (docs/evaluation.md round 18; about 30 minutes).
#   python run.py stage=ablation ablation=fpca_detail_people data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_people   # outputs go to outputs/ablation/fpca_detail_people/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs, judged on the fitted half)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own, cosine signs or sign windows, judged on the fitted half and on new people": {model: fpca, settings: {new_detail_by: auto, detail_judged_on: fitted_and_new_people}}
