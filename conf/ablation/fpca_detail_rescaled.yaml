# stage=ablation ablation=fpca_detail_rescaled: a new detail that is neither a copy nor too spread.
# Round 19: on W2-NC cosine signs lose the kinks, sign windows modulate each sample's detail between
# 0 and 1.41 within the movement (the kinks' spread widened), and a flat sign keeps the source's
# |differences| (near-copies at native rate). `new_detail_by: rescaled` flips stretches with a flat
# sign and scales each sample's detail to an RMS drawn from the training trials' own. Cross-fitted
# over the people folds; three training seeds; rows read on shared draws (docs/evaluation.md round 19;
# about 19 minutes). Nothing shipped: told apart from new people in 3 of 3 seeds in both rows.
#   python run.py stage=ablation ablation=fpca_detail_rescaled data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_detail_rescaled   # outputs go to outputs/ablation/fpca_detail_rescaled/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own or flat signs rescaled (chosen per class)": {model: fpca, settings: {new_detail_by: rescaled}}
  "fpca, flat signs rescaled in every class": {model: fpca, settings: {detail_signs: true, new_detail_by: rescaled}}
