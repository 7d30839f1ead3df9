# stage=ablation ablation=fpca_detail_matched: the rescaled detail's amplitude drawn conditionally.
# Round 19: flat signs with an RMS drawn from the whole class were told apart in 3 of 3 seeds, most
# in the careful classes; `new_detail_by: matched` draws each sample's RMS from one of the 10
# training trials nearest it in (log duration, log peak). Cross-fitted over the people folds; three
# training seeds; rows read on shared draws (docs/evaluation.md round 19; about 14 minutes).
# Nothing shipped: told apart from new people in 2 and 3 of 3 seeds, as far off as `rescaled`.
#   python run.py stage=ablation ablation=fpca_detail_matched data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_matched   # outputs go to outputs/ablation/fpca_detail_matched/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own or flat signs matched in duration and peak (chosen per class)": {model: fpca, settings: {new_detail_by: matched}}
  "fpca, flat signs matched in duration and peak in every class": {model: fpca, settings: {detail_signs: true, new_detail_by: matched}}
