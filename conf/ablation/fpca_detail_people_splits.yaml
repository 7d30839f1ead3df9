# stage=ablation ablation=fpca_detail_people_splits: fpca's detail options judged on new people over
# several inner people splits. Round 19 found the trial-level criterion biased, not only noisy:
# averaged over 5 inner splits it still ranked cosine signs first for W2-NC on 3 of 5 people folds,
# where against new people they read worst. Judged on an inner split by people
# (`detail_judged_on: fitted_and_new_people`) over 3 splits, seed 0's W2-NC chose sign windows on
# all 5 people folds (a script, docs/evaluation.md round 19). Cross-fitted over the people folds;
# three training seeds; rows read on shared draws (about 36 minutes). Nothing shipped: told apart
# from new people in 3 of 3 seeds (native W2-NC: sign windows widen the spread of its kinks).
#   python run.py stage=ablation ablation=fpca_detail_people_splits data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_people_splits   # outputs go to outputs/ablation/fpca_detail_people_splits/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs, judged on the fitted half, one split)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own, sign windows or cosine signs, judged on the fitted half and on new people, 3 people splits": {model: fpca, settings: {new_detail_by: auto, detail_judged_on: fitted_and_new_people, detail_splits: 3}}
