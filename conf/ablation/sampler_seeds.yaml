# stage=ablation ablation=sampler_seeds: the two flow samplers that conf/ablation/sampler.yaml (one
# seed) left level, the shipped 8 independent-coupling Euler steps and 4 steps of an OT-coupled
# flow (half the sampling cost), with three training seeds, beside fpca and promp.
#   python run.py -m stage=ablation ablation=sampler_seeds data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: sampler_seeds # outputs go to outputs/ablation/sampler_seeds/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides); measured with 8 sampler steps, the default then
  "flow, 8 Euler steps (shipped)": {model: flow, settings: {sample_steps: 8, sampler: euler}}
  "flow, OT coupling, 4 steps": {model: flow, settings: {coupling: ot, sample_steps: 4, sampler: euler}}
  "fpca (the classical bar)": {model: fpca, settings: {}}
  "promp (baseline)": {model: promp, settings: {}}
