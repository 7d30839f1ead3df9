# stage=ablation ablation=progressive: the 32-step flow distilled progressively (a copy learns to do two
# of its Euler steps in one, twice: 32 -> 16 -> 8; kinegen.generators.flow.distil) with three seeds,
# beside conf/ablation/reflow.yaml (reflow to 4 and 8 steps) and steps.yaml (the 32-step teacher).
#   python run.py -m stage=ablation ablation=progressive data=handovers,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: progressive   # outputs go to outputs/ablation/progressive/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, progressive from 32 to 8 steps": {model: flow, settings: {sample_steps: 32, distil: progressive, distil_sample_steps: 8, distil_lr: 5.0e-4}}
