# `dvc repro` rebuilds the study: data -> one generator per class and seed (the generators and the
# classes of the scheme in params.yaml) -> robot replays and the legibility loop (first generator) ->
# evaluation report with the leaderboard against the held-out real set.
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
      - conf/scheme
    outs:
      - outputs/data/surrogate/processed.npz
      - outputs/data/surrogate/raw:
          cache: false
  train:
    matrix:
      generator: ${generators}
      class: ${classes}
      seed: ${seeds}
    cmd: python run.py stage=train generator=${item.generator} class=${item.class} seed=${item.seed} profile=${profile}
    deps:
      - outputs/data/surrogate/processed.npz
      - src/kinegen/nn
      - src/kinegen/generators
      - src/kinegen/stages/train.py
      - src/kinegen/scheme.py
      - src/kinegen/layout.py
      - src/kinegen/data/split.py
      - conf/config.yaml
      - conf/scheme
      - conf/model
      - conf/generator/${item.generator}.yaml
      - conf/trainer
      - conf/profile/${profile}.yaml
    outs:
      - outputs/train/${profile}/${item.generator}/${item.class}/seed${item.seed}
  replay:
    matrix:
      class: ${classes}
    cmd: python run.py stage=replay class=${item.class} profile=${profile} seed=${eval_seed} threads=1
    deps:
      - outputs/data/surrogate/processed.npz
      - outputs/train/${profile}/timegan/${item.class}/seed${eval_seed}
      - src/kinegen/robot
      - src/kinegen/stages/replay.py
      - conf/robot
    outs:
      - outputs/replay/${profile}/timegan/seed${eval_seed}/${item.class}
  legibility:
    cmd: python run.py stage=legibility profile=${profile} seed=${eval_seed}
    deps:
      - outputs/data/surrogate/processed.npz
      - outputs/train/${profile}/timegan
      - src/kinegen/robot
      - src/kinegen/stages/replay.py
      - src/kinegen/evaluation/classifier.py
      - conf/robot
      - conf/evaluation
    outs:
      - outputs/legibility/${profile}/timegan/seed${eval_seed}
    metrics:
      - outputs/legibility_metrics/${profile}-timegan-seed${eval_seed}.json:
          cache: false
  evaluate:
    cmd: python run.py stage=evaluate profile=${profile} seed=${eval_seed}
    deps:
      - outputs/data/surrogate/processed.npz
      - outputs/train/${profile}/timegan
      - outputs/train/${profile}/minjerk
      - outputs/replay/${profile}/timegan/seed${eval_seed}
      - outputs/legibility/${profile}/timegan/seed${eval_seed}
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
