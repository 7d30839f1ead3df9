# kinegen: one generator per object class on transport velocity profiles (the paper's: TimeGAN).
# Compose: python run.py class=W2-C profile=paper; sweep: python run.py -m class=W1-NC,W2-C generator=timegan,minjerk
defaults:
  - _self_
  - paths: default
  - class: W1-NC
  - data: surrogate
  - model: timegan
  - generator: timegan   # timegan (paper) | timegan_lengths | minjerk
  - trainer: default
  - logger: mlflow
  - evaluation: default
  - robot: icub
  - profile: quick

stage: train          # prepare | train | evaluate | replay | legibility
seed: 0
force: false          # train: retrain even if outputs/train/... holds a finished run of this config
threads: null        # torch threads per job; 1 when jobs run in parallel (hydra/launcher=joblib)
profile_name: ???     # set by the profile

# Training length and batches (kinegen.data.batches.Schedule).
train:
  unit: iterations    # iterations (reference code) | epochs (passes over the class)
  embedding: 2000     # per phase, in `unit`
  supervised: 2000
  joint: 2000
  batch_size: 15
  generator_steps: ${model.generator_steps}
  checkpoint_every: 200  # iterations between crash-safety checkpoints; a re-run resumes (0: off)

# Training budgets of generators whose own config group the profile cannot reach (set per profile;
# each is resolved into that generator's config, e.g. generator.model.steps of the flow).
budget:
  flow_steps: 2000

generation:
  n: null             # profiles to write; null = as many as the class has real trials
  lengths: copy       # copy (reference) | empirical; used only by models trained with masked losses
  threshold: 0.005    # m/s; values under it are dropped to restore each profile's length (paper)

hydra:
  run:
    dir: ${paths.outputs}/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${paths.outputs}/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  callbacks:
    mlflow_parent:
      _target_: kinegen.tracking.sweep.MlflowSweepCallback
  job:
    chdir: false
  job_logging:
    loggers:
      lightning.pytorch:      # Lightning has its own console handler: do not print twice
        propagate: false
      openTSNE:
        level: WARNING
      be.kuleuven.dtai.distance:  # dtaidistance logs every distance matrix at INFO
        level: WARNING
