# stage=ablation ablation=fpca_mix: where fpca's fine detail comes from. Until now a sample's fine
# detail (the components past `coarse`) was its source trial's own, so however much coarse noise it
# took, a sample sat next to its source in the features that are mostly fine detail: on the surrogate
# the battery read its samples below the real-vs-real floor (nearer) in 3 of 3 seeds at native rate.
# `detail_mix` blends it with a same-person neighbour's, rescaled to the source's roughness. Three
# training seeds.
#   python run.py -m stage=ablation ablation=fpca_mix data=surrogate,handovers,reach_size profile=quick hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_mix   # outputs go to outputs/ablation/fpca_mix/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, the source's own detail (detail_mix 0)": {model: fpca, settings: {detail_mix: 0.0}}
  "fpca, detail a quarter from a neighbour (detail_mix 0.25)": {model: fpca, settings: {detail_mix: 0.25}}
  "fpca, detail half from a neighbour (detail_mix 0.5)": {model: fpca, settings: {detail_mix: 0.5}}
