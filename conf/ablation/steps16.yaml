# stage=ablation ablation=steps16: the flow with 16 Euler steps (half the cost of the shipped 32)
# over three seeds on handovers, beside conf/ablation/steps.yaml's 8 and 32 (same seeds and floors).
#   python run.py stage=ablation ablation=steps16 data=handovers threads=2
name: steps16       # outputs go to outputs/ablation/steps16/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, 16 Euler steps": {model: flow, settings: {sample_steps: 16}}
