# stage=ablation ablation=steps: the flow's Euler steps (8, the first design; 16; 32, shipped since) with three seeds
# (the rows differ only in sampling: one fit per seed, sampled three ways),
# after one seed on handovers showed its native-rate AUC falling with more steps (few-step Euler
# sampling averages the fine shape away). fpca and promp: conf/ablation/persons.yaml (same seeds).
# Round 22 (every repeat on rows of its own; training people, seeds 0-2, worst margin, told apart
# in): 8 Euler +5.8 ± 0.5 / +5.0 ± 0.6 (handovers / reach_size; 3 and 3 of 3), 16 Euler +3.1 ± 0.2 /
# +3.3 ± 0.6 (2, 3), 32 Euler +2.1 ± 0.2 / +2.8 ± 0.6 (0, 1), 16 Adams-Bashforth +1.8 ± 0.3 / +3.0 ±
# 0.2 (1, 1), 20 Adams-Bashforth +1.8 ± 0.5 / +3.1 ± 0.4 (1, 1): ab2 at 16 steps shipped after
# ablation=steps_ab2 (five seeds).
#   python run.py -m stage=ablation ablation=steps data=handovers,reach_size hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: steps         # outputs go to outputs/ablation/steps/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, 8 Euler steps (first design)": {model: flow, settings: {sample_steps: 8, sampler: euler}}
  "flow, 16 Euler steps": {model: flow, settings: {sample_steps: 16, sampler: euler}}
  "flow, 32 Euler steps (rounds 6-21)": {model: flow, settings: {sample_steps: 32, sampler: euler}}
  "flow, 16 Adams-Bashforth steps (shipped)": {model: flow, settings: {sample_steps: 16, sampler: ab2}}
  "flow, 20 Adams-Bashforth steps": {model: flow, settings: {sample_steps: 20, sampler: ab2}}
