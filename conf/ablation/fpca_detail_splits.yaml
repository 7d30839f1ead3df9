# stage=ablation ablation=fpca_detail_splits: fpca's choice of fine detail made stable. Round 18
# read a per-class mix within both ways in 3 of 3 seeds (sign windows where not careful, cosine
# signs where careful) that no rule chose: the inner split's scores of cosine signs and sign windows
# spread by 0.02-0.04 from one split to the next (round 19, a script over 5 inner seeds), as much as
# they differ, so each people fold's refit chose for itself. `detail_splits` averages the scores
# over that many inner splits; `detail_rule: one_se` then takes the least changed option (own, sign
# windows, cosine signs) within one standard error of the best (CART's one-standard-error rule).
# The rule was written after round 18's mix was seen: its surrogate result is not independent
# evidence; the real sets' choices are the check that it keeps what they chose. Cross-fitted over
# the people folds; three training seeds; rows read on shared draws (docs/evaluation.md round 19;
# about 38 minutes). Nothing shipped: both averaged rows remove the near-copies against the training
# people but are told apart from new people in 1 and 2 of 3 seeds (shipped: 1), at 7-9x the fit.
#   python run.py stage=ablation ablation=fpca_detail_splits data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_splits   # outputs go to outputs/ablation/fpca_detail_splits/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs, one inner split, nearest)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own, sign windows or cosine signs, 5 inner splits, nearest": {model: fpca, settings: {new_detail_by: auto, detail_splits: 5}}
  "fpca, own, sign windows or cosine signs, 5 inner splits, least changed within one SE": {model: fpca, settings: {new_detail_by: auto, detail_splits: 5, detail_rule: one_se}}
