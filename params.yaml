# Parameters of the DVC pipeline (dvc.yaml); `dvc exp run -S profile=smoke` overrides them.
profile: quick
generators: [timegan, minjerk]
classes: [W1-NC, W2-NC, W1-C, W2-C]
seeds: [0]
eval_seed: 0
