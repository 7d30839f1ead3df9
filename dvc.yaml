# `dvc repro` rebuilds the study: data -> one TimeGAN per class and seed -> evaluation report.
# Each stage calls run.py with explicit overrides; Hydra composes the rest from conf/.
vars:
  - params.yaml
stages:
  prepare:
    cmd: python run.py stage=prepare profile=${profile} logger=none
    deps:
      - run.py
      - src/kinegen/data
      - conf/data
    outs:
      - outputs/data/surrogate/processed.npz
      - outputs/data/surrogate/raw:
          cache: false
  train:
    matrix:
      class: ${classes}
      seed: ${seeds}
    cmd: python run.py stage=train class=${item.class} seed=${item.seed} profile=${profile}
    deps:
      - outputs/data/surrogate/processed.npz
      - src/kinegen/models
      - src/kinegen/stages/train.py
      - conf/config.yaml
      - conf/class/${item.class}.yaml
      - conf/model
      - conf/trainer
      - conf/profile/${profile}.yaml
    outs:
      - outputs/train/${profile}/${item.class}/seed${item.seed}
  evaluate:
    cmd: python run.py stage=evaluate profile=${profile} seed=${eval_seed}
    deps:
      - outputs/data/surrogate/processed.npz
      - outputs/train/${profile}/W1-NC/seed${eval_seed}
      - outputs/train/${profile}/W2-NC/seed${eval_seed}
      - outputs/train/${profile}/W1-C/seed${eval_seed}
      - outputs/train/${profile}/W2-C/seed${eval_seed}
      - src/kinegen/evaluation
      - src/kinegen/stages/evaluate.py
      - conf/evaluation
      - conf/profile/${profile}.yaml
    outs:
      - outputs/report
    metrics:
      - outputs/metrics.json:
          cache: false
    plots:
      - outputs/plots/accuracy.csv:
          cache: false
          x: task
          y: test
          template: bar_horizontal
