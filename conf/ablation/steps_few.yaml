# stage=ablation ablation=steps_few: fewer passes than the shipped 16 Adams-Bashforth steps, for the
# flow's sampling target (1000 profiles < 1 s at 58 GFLOP/s: 16 ab2 steps read 1.28-1.64 s projected
# on the nineteenth stop's VM, where 32 Euler steps read 3.0-3.3 s), second and third order
# (`sampler: ab3`: one pass a step after a Heun first step), three training seeds, one fit per seed.
# Round 22 (training people, seeds 0-2, handovers / reach_size, told apart in): 16 ab2 +1.8 ± 0.3 /
# +3.0 ± 0.2 (1, 1); 12 ab2 +1.9 ± 0.4 / +3.0 ± 0.4 (0, 1); 8 ab2 +2.6 / +3.4 (2, 2); 12 ab3 +1.8 /
# +3.4 (0, 1); 8 ab3 +2.4 / +4.1 (2, 3). 12 ab2 level with 16: the next candidate (not shipped).
#   python run.py -m stage=ablation ablation=steps_few data=handovers,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1 evaluation.battery.jobs=1
name: steps_few     # outputs go to outputs/ablation/steps_few/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class per battery repeat (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, 16 Adams-Bashforth steps (shipped)": {model: flow, settings: {sample_steps: 16, sampler: ab2}}
  "flow, 12 Adams-Bashforth steps": {model: flow, settings: {sample_steps: 12, sampler: ab2}}
  "flow, 8 Adams-Bashforth steps": {model: flow, settings: {sample_steps: 8, sampler: ab2}}
  "flow, 12 third-order Adams-Bashforth steps (13 passes)": {model: flow, settings: {sample_steps: 12, sampler: ab3}}
  "flow, 8 third-order Adams-Bashforth steps (9 passes)": {model: flow, settings: {sample_steps: 8, sampler: ab3}}
