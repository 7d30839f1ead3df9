# stage=ablation ablation=reflow: the flow distilled by reflow into a few-step sampler (its own 32-step
# samples' noise -> shape pairs teach a copy of it; kinegen.generators.flow.distil), to 4 and 8 steps,
# with three seeds. The 32-step flow it is distilled from (the same teacher: same seeds and
# settings) is a row of conf/ablation/steps.yaml; fpca and promp on the same seeds: persons.yaml.
#   python run.py -m stage=ablation ablation=reflow data=handovers,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: reflow        # outputs go to outputs/ablation/reflow/ (paths.ablation)
defaults:
  - /generator@models.flow: flow

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "flow, reflow from 32 to 4 steps": {model: flow, settings: {sample_steps: 32, distil: reflow, distil_sample_steps: 4, sampler: euler}}
  "flow, reflow from 32 to 8 steps": {model: flow, settings: {sample_steps: 32, distil: reflow, distil_sample_steps: 8, sampler: euler}}
