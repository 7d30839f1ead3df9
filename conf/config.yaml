# kinegen: generators of transport velocity profiles per object class or conditioned on the
# object's properties (the paper's: one TimeGAN per class). The classes come from the property
# scheme (`scheme` group, kinegen.scheme; the study's 2 x 2 by default).
# Compose: python run.py class=W2-C profile=paper; sweep: python run.py -m class=W1-NC,W2-C generator=timegan,minjerk
defaults:
  - _self_
  - paths: default
  - scheme: garello2021   # garello2021 (the study's W1/W2 x C/NC) | fill3 | size3 | grams | fill3_grams | none
  - data: surrogate
  - model: timegan
  - generator: timegan   # timegan (paper) | timegan_lengths | minjerk | promp | fpca | flow | diffusion
  - trainer: default
  - logger: mlflow
  - evaluation: default
  - robot: icub
  - ablation: shapes
  - profile: quick

stage: train          # prepare | train | evaluate | replay | legibility | sample | benchmark | crossfit | ablation | generalise | independent
class: null           # one class of the scheme (e.g. W2-C); null: every class, one after another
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

# stage=sample: n profiles of a trained generator for class= or for property values
sample:
  n: 5
  values: null        # e.g. {weight: 1.4, careful: 1} (generators conditioned on properties); null: class=
  duration_s: null    # a fixed movement duration (generators that take one, e.g. flow)
  person: population  # population (the training people, in proportion to their trials) | new (a new person) | a training person's id (generators that model the person: fpca)
  seed: 0             # of the draw (the generator's training seed is `seed`)
  name: null          # folder under outputs/samples/...; default: the class or the values

# stage=benchmark (make benchmark): this dataset's generators against its held-out people, added to
# the cross-dataset board in paths.benchmark (outputs/benchmark/report.html)
independent:          # stage=independent: a second test of the verdicts: of "within against the training people" (random forests, the energy permutation test, strict copying), and the battery's ways again with other learners
  generators: [fpca, flow, diffusion, promp]  # trained synthetic sets read (outputs/.../train/<profile>/<generator>/)
  trial_tests: true   # the training people's random forests, energy test and strict copying, per class (about 10 min a class on two cores); false: the second battery alone
  draws: 20           # random-forest draws per generator and feature set (5 until round 12: its floor was narrow, docs/evaluation.md round 11)
  energy_resamples: 999  # permutations of the energy test (its p-values' resolution: 1 / (resamples + 1))
  battery:            # merged over evaluation.battery: its folds, floors, sizes and rule, with these tests and ways (modes: [] skips it)
    tests: [forest_dct, forest_native]  # random forests (not the battery's gradient boosting) on the DCT features (which no battery classifier reads) and on the native-rate ones
    modes: [new_people]  # the way with no second test until round 17 (the training people have the forests, energy test and strict copying above); add fitted for both
    floor_draws: 20     # fewer than the battery's 30: a forest AUC costs about 1 s (two cores: about 10 min on the surrogate)
benchmark:
  generators: [timegan, minjerk, promp, fpca, flow, diffusion]
  datasets: [surrogate, handovers, reach_size]  # make benchmark's datasets and the board's column order
  robot: true         # replay one profile of each dataset's best generator on iCub (robot.replay.index)

# stage=generalise: fitted without one level of a property, judged on that level (held-out condition)
generalise:
  property: null      # an ordered property of the scheme; null: the first with two levels or more
  levels: null        # labels of the levels to hold out, one fit each (e.g. [M]); null: every level
  n: 150              # profiles drawn per held-out class

generation:
  n: null             # profiles to write; null = as many as the class has real trials
  lengths: copy       # copy (reference) | empirical; used only by models trained with masked losses
  threshold: ${oc.select:data.restore_threshold,0.005}  # m/s (paper); in the data's unit: values under it are dropped to restore each profile's length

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
