# stage=ablation ablation=steps_ab2: the flow's sampler of rounds 6-21 (32 Euler steps) against 16
# Adams-Bashforth steps (`sampler: ab2`: second order at one network pass a step, half the shipped
# sampling cost), five training seeds, the second test's forests on every row and seed: after
# ablation=steps (round 22, every battery repeat on rows of its own) read the two level within the
# seed spread (handovers +1.8 ± 0.3 against +2.1 ± 0.2, reach_size +3.0 ± 0.2 against +2.8 ± 0.6)
# but told apart from handovers' training people in 1 of 3 seeds against 0 of 3.
# Round 22 (training people, worst margin over seeds 0-4, told apart in): handovers 32 Euler +2.1 ±
# 0.2 (0 of 5), 16 ab2 +1.8 ± 0.2 (1 of 5: native +2.16, where Euler read +1.98); reach_size +2.7 ±
# 0.6 (2 of 5) and +2.9 ± 0.6 (2 of 5); paired by seed the differences are under the seed spread,
# the forests alike (0.54-0.63 against floors 0.47-0.52). Shipped: 16 ab2 steps, half the passes.
#   python run.py -m stage=ablation ablation=steps_ab2 data=handovers,reach_size profile=quick logger=none threads=1
name: steps_ab2     # outputs go to outputs/ablation/steps_ab2/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class per battery repeat (the battery's max_per_side)
seeds: [0, 1, 2, 3, 4]  # training seeds of every row
forest_draws: 5     # the second test's random forests on every row and seed, 5 draws per class
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, 32 Euler steps (rounds 6-21)": {model: flow, settings: {sample_steps: 32, sampler: euler}}
  "flow, 16 Adams-Bashforth steps (shipped)": {model: flow, settings: {sample_steps: 16, sampler: ab2}}
