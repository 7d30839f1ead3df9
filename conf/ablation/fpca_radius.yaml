# stage=ablation ablation=fpca_radius: how fpca's `neighbours: auto` judges its smoothing on the inner
# split. The first design fitted the inner model (half of every person's trials) with the fitted
# model's k, so its neighbourhoods were twice as wide and its noise larger than the fitted model's:
# the fitted model's samples came out nearer their sources than new trials are (the battery's
# copying check on handovers, 2 of 3 seeds: ablation=fpca_detail). `match_radius` scales the inner
# k by its share of the trials; k up to 80 beside it. Three training seeds. Every row pins
# `novelty_space: vectors`, the rule it was measured with (profiles since: ablation=fpca_novelty).
#   python run.py -m stage=ablation ablation=fpca_radius data=surrogate,handovers,reach_size profile=quick hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_radius   # outputs go to outputs/ablation/fpca_radius/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, the inner split's k as the fitted model's, k up to 40 (the first design)": {model: fpca, settings: {match_radius: false, neighbour_choices: [5, 10, 20, 40], coarse: 0.99, novelty_space: vectors}}
  "fpca, the inner split's neighbourhoods as wide as the fitted model's, k up to 80": {model: fpca, settings: {match_radius: true, neighbour_choices: [5, 10, 20, 40, 80], coarse: 0.99, novelty_space: vectors}}
  "fpca, as wide, noise in 90 % of the shape variance": {model: fpca, settings: {match_radius: true, neighbour_choices: [5, 10, 20, 40, 80], coarse: 0.9, novelty_space: vectors}}
