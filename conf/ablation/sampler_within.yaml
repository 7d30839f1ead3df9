# stage=ablation ablation=sampler_within: minibatch OT within each property setting (coupling:
# ot_within), after plain OT across the surrogate's classes failed (conf/ablation/sampler.yaml),
# on the two sets with several classes, beside the shipped flow, fpca and promp.
#   python run.py -m stage=ablation ablation=sampler_within data=surrogate,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: sampler_within  # outputs go to outputs/ablation/sampler_within/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: null         # training seeds of every row (null: [seed])
rows:               # name -> a model of `models` and its settings (generator.model overrides); measured with 8 sampler steps, the default then
  "flow, 8 Euler steps (shipped)": {model: flow, settings: {sample_steps: 8}}
  "flow, OT within each setting, 4 steps": {model: flow, settings: {coupling: ot_within, sample_steps: 4}}
  "flow, OT within each setting, 8 steps": {model: flow, settings: {sample_steps: 8, coupling: ot_within}}
  "fpca (the classical bar)": {model: fpca, settings: {}}
  "promp (baseline)": {model: promp, settings: {}}
