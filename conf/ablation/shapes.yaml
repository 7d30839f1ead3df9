# stage=ablation: the shape models' settings switched on and off, every row fitted on this dataset's
# training people and judged by the battery both ways (held-out people, training people) against
# one set of floors, with promp as the simple baseline.
#   python run.py stage=ablation data=handovers            -> outputs/ablation/report.md
name: shapes          # outputs go to outputs/ablation/shapes/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.diffusion: diffusion
  - /generator@models.promp: promp

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: null         # training seeds of every row (null: [seed]; a list: the spread across them in the report)
forest_draws: 0     # > 0: the second test's random forests (kinegen.evaluation.independent) on every row and seed, this many draws per class, in the report
crossfit: false     # true: every row and seed also fitted without each people fold, the new-people way over every person (as the board; fpca-fast generators)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "first flow (grid, kde, no EMA)": {model: flow, settings: {lengths: grid, durations: kde, ema: 0.0}}
  "own lengths only": {model: flow, settings: {lengths: own, durations: kde, ema: 0.0}}
  "all three (own, shrunk, EMA)": {model: flow, settings: {lengths: own, durations: shrunk, ema: 0.995}}
  "all but own lengths": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995}}
  "all but shrunk durations": {model: flow, settings: {lengths: own, durations: kde, ema: 0.995}}
  "all but EMA": {model: flow, settings: {lengths: own, durations: shrunk, ema: 0.0}}
  "all three, 48 channels": {model: flow, settings: {lengths: own, durations: shrunk, ema: 0.995, channels: 48}}
  "diffusion, all three": {model: diffusion, settings: {lengths: own, durations: shrunk, ema: 0.995}}
  "promp (baseline)": {model: promp, settings: {}}
