# stage=ablation ablation=fpca_detail: where fpca's local density moves a sample and where it keeps
# its source trial's own. `coarse` (the share of the shape variance whose components get noise; the
# rest is the source's fine detail) at 0.99 (the first local design), 0.9 and 0.8, and
# `source_duration` (the source trial's duration kept, so its fine detail is not stretched to
# another length); three training seeds. Every row with the inner split of its time (match_radius
# false, k up to 40); the shipped settings since: ablation=fpca_radius.
#   python run.py -m stage=ablation ablation=fpca_detail data=surrogate,handovers,reach_size profile=quick hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_detail   # outputs go to outputs/ablation/fpca_detail/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
# the inner rule these rows were measured with (the first design; since: match_radius, k up to 80,
# novelty among profiles: ablation=fpca_radius, fpca_novelty)
first: &first {match_radius: false, neighbour_choices: [5, 10, 20, 40], novelty_space: vectors}
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, noise in 99 % of the shape variance (the first local design)": {model: fpca, settings: {<<: *first, coarse: 0.99}}
  "fpca, noise in 90 %": {model: fpca, settings: {<<: *first, coarse: 0.9}}
  "fpca, noise in 80 %": {model: fpca, settings: {<<: *first, coarse: 0.8}}
  "fpca, 99 %, the source's duration": {model: fpca, settings: {<<: *first, coarse: 0.99, source_duration: true}}
  "fpca, 80 %, the source's duration": {model: fpca, settings: {<<: *first, coarse: 0.8, source_duration: true}}
