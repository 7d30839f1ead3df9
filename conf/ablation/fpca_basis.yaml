# stage=ablation ablation=fpca_basis: fpca's basis kept whole (variance 1: every component up to the
# grid's size, shipped since) against 99.99 % of the shape variance (the first local design), so that
# a sample's fine detail is all of its source trial's, not the part the truncated basis holds; three
# training seeds.
#   python run.py -m stage=ablation ablation=fpca_basis data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_basis    # outputs go to outputs/ablation/fpca_basis/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, 99.99 % of the variance, at most 64 components (the first local design)": {model: fpca, settings: {variance: 0.9999, max_components: 64}}
  "fpca, every component (variance 1, up to 512: shipped)": {model: fpca, settings: {variance: 1.0, max_components: 512}}
  "promp (baseline)": {model: promp, settings: {}}
