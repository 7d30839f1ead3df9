# stage=ablation ablation=fpca: the functional-PCA baseline's settings switched one at a time, every
# row fitted with three training seeds on this dataset's training people and judged by the battery
# both ways against one set of floors, with promp as the simple baseline.
#   python run.py -m stage=ablation ablation=fpca data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca          # outputs go to outputs/ablation/fpca/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row (the spread across them is the table's last part)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (local, auto)": {model: fpca, settings: {}}
  "mixture density (the first design, its 99.99 % basis)": {model: fpca, settings: {density: mixture, variance: 0.9999, max_components: 64}}
  "local, 10 neighbours": {model: fpca, settings: {neighbours: 10}}
  "local, not shrunk": {model: fpca, settings: {shrunk: false}}
  "local, noise in every component": {model: fpca, settings: {coarse: 1.0}}
  "64-point grid, 16 components, mixture (the first design's sizes)": {model: fpca, settings: {grid: 64, max_components: 16, density: mixture}}
  "promp (baseline)": {model: promp, settings: {}}
