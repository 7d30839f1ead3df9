# Parameters of the DVC pipeline (dvc.yaml); `dvc exp run -S profile=smoke` overrides them.
profile: quick
generators: [timegan, minjerk]  # dvc repro; make run trains run_generators
run_generators: [timegan, minjerk, promp, flow]
classes: [W1-NC, W2-NC, W1-C, W2-C]  # the classes of the scheme (conf/scheme/garello2021.yaml)
seeds: [0]
eval_seed: 0
benchmark_generators: [timegan, flow, diffusion, promp, fpca, minjerk]  # make benchmark (TimeGAN first: its jobs are the longest)
crossfit_generators: [flow, diffusion, promp, fpca, minjerk]  # make benchmark: refitted per people fold (flow, diffusion first: the longest)
benchmark_datasets: [surrogate, reach_size, handovers]
