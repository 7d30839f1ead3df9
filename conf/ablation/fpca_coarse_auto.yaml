# stage=ablation ablation=fpca_coarse_auto: how much of the shape the density moves, chosen per
# class on the inner split. Round 20: with native-rate noise, coarse 0.9 (1-2 components moved)
# left the surrogate's shapes near-copies of the trials fitted in 1 of 3 seeds, coarse 0.99 cured
# that but was told apart from reach_size's new people in 1 of 3. `coarse: auto` fits both and
# keeps the one whose best detail option the inner split (the one detail_signs auto reads) scores
# nearest 0.5. Cross-fitted over the people folds; three training seeds; shared draws.
# Round 20 (surrogate, 31 min beside the benchmark): +1.9 ± 0.5, told apart from new people in 1 of
# 3 (seed 0, DTW W2-C, from the cross-fits' choices), training people within 3 of 3 (+0.9 ± 1.2);
# the shipped row +1.8 ± 0.2 within 3 of 3, near-copies 1 of 3. A trade, not shipped.
#   python run.py stage=ablation ablation=fpca_coarse_auto data=<surrogate|handovers|reach_size> profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_coarse_auto   # outputs go to outputs/ablation/fpca_coarse_auto/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or native-rate noise, coarse 0.9)": {model: fpca, settings: {}}
  "fpca, own or native-rate noise, coarse 0.9 or 0.99 (chosen per class)": {model: fpca, settings: {coarse: auto}}
