# stage=ablation ablation=fpca_novelty: where fpca's `smoothing: auto` measures how new its samples
# are on the inner split. The first design measured it among the standardised vectors [scores, log
# duration, log peak], where a sample's fine detail is its source trial's own, so the coarse noise
# had to make up all of the distance a new trial has (its own detail included): on the surrogate it
# chose h up to 2.5 where the battery's copying check was content at 0.5, and the native-rate test
# found the noise. `novelty_space: profiles` measures it among the rendered profiles (m/s,
# zero-padded), as the battery's copying check does; `coarse` among the standardised columns that
# take noise (the fine detail a sample copies from its source left out: round 10). Three training seeds.
#   python run.py -m stage=ablation ablation=fpca_novelty data=surrogate,handovers,reach_size profile=quick hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_novelty   # outputs go to outputs/ablation/fpca_novelty/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca

n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca, novelty among vectors (the first design)": {model: fpca, settings: {novelty_space: vectors}}
  "fpca, novelty among profiles": {model: fpca, settings: {novelty_space: profiles}}
  "fpca, novelty among profiles, the inner k as the fitted model's": {model: fpca, settings: {novelty_space: profiles, match_radius: false}}
  "fpca, novelty among the coarse columns": {model: fpca, settings: {novelty_space: coarse}}
