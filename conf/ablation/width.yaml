# stage=ablation ablation=width: the flow's network narrower (`channels`: 24 shipped, 16; with 16, a
# progressive student to 16 steps), the cheapest way to its sampling target (1000 profiles < 1 s at 58 GFLOP/s: the shipped 24 channels
# take 2.2 s projected; the convolutions' cost goes with channels squared), every other setting
# shipped; three training seeds. Measured (docs/evaluation.md round 14): both narrower rows told apart from
# the training people in more seeds (reach_size 3 of 3 against 2 of 3), so the flow keeps 24 channels.
# Sampling cost: benchmarks/generator_cost.py --only "flow, 16 channels".
#   python run.py -m stage=ablation ablation=width data=handovers,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: width         # outputs go to outputs/ablation/width/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, 24 channels (round 14's shipped)": {model: flow, settings: {channels: 24, sampler: euler, sample_steps: 32}}
  "flow, 16 channels": {model: flow, settings: {channels: 16, sampler: euler, sample_steps: 32}}
  "flow, 16 channels, progressive to 16 steps": {model: flow, settings: {channels: 16, sample_steps: 32, distil: progressive, distil_sample_steps: 16, distil_lr: 5.0e-4}}
