# stage=ablation ablation=persons: the person as a condition of the learned shape models (a learnt
# embedding per training person with person dropout, and a random intercept of the duration model)
# against the properties-only first design, with fpca (the classical bar) and promp (the simple
# baseline), every row fitted with three training seeds and judged by the battery both ways.
# (The diffusion model with persons, one seed: docs/evaluation.md.)
#   python run.py -m stage=ablation ablation=persons data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: persons          # outputs go to outputs/ablation/persons/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides); measured with 8 sampler steps, the default then
  "flow, properties only (the first design)": {model: flow, settings: {sample_steps: 8, persons: none, sampler: euler}}
  "flow, person embedding": {model: flow, settings: {sample_steps: 8, persons: embedding, sampler: euler}}
  "fpca (the classical bar)": {model: fpca, settings: {}}
  "promp (baseline)": {model: promp, settings: {}}
