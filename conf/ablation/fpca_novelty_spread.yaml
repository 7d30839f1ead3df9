# stage=ablation ablation=fpca_novelty_spread: between round 16's two rows of ablation=fpca_sources
# (spread sources, 99 % smoothed): at the novelty target 1 within against new people in 3 of 3 seeds
# but near-copies of the training people in 2 of 3; at 1.3 no near-copies but told apart from new
# people in 2 of 3. A target between, 1.15. The targets were read off those verdicts (the board's
# own people), so a row that passes here is a lead, not a held-out choice (docs/evaluation.md
# round 16). Cross-fitted over the people folds; three training seeds (about 11 minutes).
#   python run.py stage=ablation ablation=fpca_novelty_spread data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_novelty_spread   # outputs go to outputs/ablation/fpca_novelty_spread/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, spread sources, 99 % smoothed, novelty 1.15": {model: fpca, settings: {sources: spread, coarse: 0.99, novelty: 1.15}}
