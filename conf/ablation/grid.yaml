# stage=ablation ablation=grid: round 2, after conf/ablation/shapes.yaml measured the phase grid
# ahead of own lengths (outputs/ablation/shapes/report.md, docs/evaluation.md): the grid model's capacity,
# budget and resolution, beside the shipped flow and promp.
#   python run.py -m stage=ablation ablation=grid data=surrogate,reach_size 
name: grid          # outputs go to outputs/ablation/grid/ (paths.ablation)
defaults:
  - /generator@models.flow: flow
  - /generator@models.diffusion: diffusion
  - /generator@models.promp: promp

n: 150
seeds: null         # training seeds of every row (null: [seed]; a list: the spread across them in the report)
rows:
  "shipped flow (grid, shrunk, EMA)": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995}}
  "48 channels": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995, channels: 48}}
  "2x steps": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995, steps: 2000}}
  "128-point grid": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995, grid: 128}}
  "guidance 1.5": {model: flow, settings: {lengths: grid, durations: shrunk, ema: 0.995, guidance: 1.5}}
  "diffusion (grid, shrunk, EMA)": {model: diffusion, settings: {lengths: grid, durations: shrunk, ema: 0.995}}
  "promp (baseline)": {model: promp, settings: {}}
