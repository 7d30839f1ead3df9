# stage=ablation ablation=fpca_new_detail: a sample's fine detail made new, or its novelty measured
# where the battery found it too near. With the shipped settings fpca's samples keep their source
# trial's fine detail (the components past `coarse`), and on the surrogate the battery reads them
# nearer their sources than new trials in 2 of 3 seeds (native, DTW, shape: round 11). `detail_signs`
# draws every cosine coefficient's sign of that detail anew (its energy per frequency kept);
# `novelty_space: shape_features` chooses the smoothing by novelty among the battery's shape
# features; `detail_signs: auto` chooses between own and new detail per class on an inner split of
# the training trials (the battery's trial-level shape and native tests, nearest 0.5); `signs_from`
# keeps the signs of the detail's lowest cosine coefficients. Three training seeds.
#   python run.py -m stage=ablation ablation=fpca_new_detail data=surrogate,handovers,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_new_detail   # outputs go to outputs/ablation/fpca_new_detail/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, the source's own detail (round 11's shipped)": {model: fpca, settings: {detail_signs: false}}
  "fpca, the detail's cosine signs drawn anew": {model: fpca, settings: {new_detail_by: cosine, detail_signs: true}}
  "fpca, the detail's signs drawn anew above its lowest 10 % of coefficients": {model: fpca, settings: {detail_signs: true, signs_from: 0.1}}
  "fpca, the detail's signs drawn anew above its lowest 25 % of coefficients": {model: fpca, settings: {detail_signs: true, signs_from: 0.25}}
  "fpca, novelty among the battery's shape features": {model: fpca, settings: {novelty_space: shape_features, detail_signs: false}}
  "fpca, own or new detail chosen on the inner split": {model: fpca, settings: {detail_signs: auto}}
