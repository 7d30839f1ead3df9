# stage=ablation ablation=sampler: fewer sampler steps for the flow (issue 30: sampling 1000 profiles
# in < 1 s at 58 GFLOP/s), with a straighter coupling (minibatch optimal transport) and with the
# sampler settings chosen on an inner split of the training trials (sample_steps / guidance: auto),
# beside the shipped flow, fpca (the classical bar) and promp (the simple baseline).
#   python run.py -m stage=ablation ablation=sampler data=surrogate,handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: sampler       # outputs go to outputs/ablation/sampler/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.fpca: fpca
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: null         # training seeds of every row (null: [seed])
rows:               # name -> a model of `models` and its settings (generator.model overrides); measured with 8 sampler steps, the default then
  "flow, 8 Euler steps (shipped)": {model: flow, settings: {sample_steps: 8, sampler: euler}}
  "flow, 4 steps": {model: flow, settings: {sample_steps: 4, sampler: euler}}
  "flow, OT coupling, 8 steps": {model: flow, settings: {sample_steps: 8, coupling: ot, sampler: euler}}
  "flow, OT coupling, 4 steps": {model: flow, settings: {coupling: ot, sample_steps: 4, sampler: euler}}
  "flow, steps and guidance chosen on an inner split": {model: flow, settings: {sample_steps: auto, guidance: auto, sampler: euler}}
  "flow, OT coupling, chosen on an inner split": {model: flow, settings: {coupling: ot, sample_steps: auto, guidance: auto, sampler: euler}}
  "fpca (the classical bar)": {model: fpca, settings: {}}
  "promp (baseline)": {model: promp, settings: {}}
