# stage=ablation ablation=fpca_sign_windows: fpca's new detail with its kinks kept. Round 16 found
# the surrogate's one remaining new-people cell (native-rate W2-NC) in the detail drawn anew by
# cosine sign flips: the spectrum kept, the kinks spread over the movement (the jerk's peakedness
# 0.46 SD low against new people). `new_detail_by: windows` multiplies the source's own detail by a
# smooth random sign instead (sine windows of `sign_window` grids): kinks stay, stretches flip. The
# detail's source is still chosen per class (`detail_signs: auto`: own or drawn anew, on an inner
# split of the training trials). Cross-fitted over the people folds; three training seeds
# (docs/evaluation.md round 17; about 38 minutes). Nothing shipped: level over the seeds.
#   python run.py stage=ablation ablation=fpca_sign_windows data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_sign_windows   # outputs go to outputs/ablation/fpca_sign_windows/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: new detail by cosine signs)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, new detail by sign windows of one grid": {model: fpca, settings: {new_detail_by: windows, sign_window: 1.0}}
  "fpca, new detail by whichever of cosine signs and sign windows the inner split reads nearer": {model: fpca, settings: {new_detail_by: auto}}
