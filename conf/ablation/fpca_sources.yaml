# stage=ablation ablation=fpca_sources: how fpca's local density picks the trials its samples grow
# from, and how much of the shape it smooths. The first design draws a set's source trials with
# replacement (a bootstrap): a set of as many samples as trials repeats about 37 % of them, and two
# samples of one source are near-twins that no set of real trials has; a random-fold classifier learns
# one twin and finds the other, so even exact copies of the other people read 0.61 against their own
# trials' 0.49 on the surrogate's W2-C shape test (docs/evaluation.md round 15). `sources: spread`
# takes every trial once before any twice; `coarse: 0.99` smooths the components that explain 99 %
# of the shape variance (5 on the surrogate, 10-11 on the real sets) instead of 90 % (1-2 and 5-6),
# so less of a sample's shape is detail drawn anew; `novelty: 1.3` asks the inner split for samples
# 1.3 times as far from the fitted trials as new trials are (spread sources pair every trial with a
# sample, so DTW read them nearer their sources at 1.0: chosen on seed 0's cross-fits, round 15;
# over 3 seeds, round 16: at 1.0 within against new people in 3 of 3, near-copies in 2 of 3). Cross-fitted over the people folds
# (`crossfit: true`), as the board's new-people way is; three training seeds (26 minutes on the 2-core VM).
#   python run.py stage=ablation ablation=fpca_sources data=surrogate profile=quick logger=none threads=1
name: fpca_sources   # outputs go to outputs/ablation/fpca_sources/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, bootstrap sources (shipped)": {model: fpca, settings: {sources: bootstrap}}
  "fpca, spread sources, 99 % smoothed": {model: fpca, settings: {sources: spread, coarse: 0.99}}
  "fpca, spread sources, 99 % smoothed, novelty 1.3": {model: fpca, settings: {sources: spread, coarse: 0.99, novelty: 1.3}}
