# stage=ablation ablation=fpca_novelty_shape: the novelty fpca's smoothing aims at (`novelty`: 1, as
# new as new trials of the same people among whole profiles, shipped) raised, after the second test
# (stage=independent, round 21) read the surrogate's samples nearer the trials fitted than a real
# half in every class (random forests on the shape and DCT features, about 0.06 below the floor's
# mean): the smoothing is chosen with each sample's own detail, and the noise redrawn above 2 Hz
# afterwards moves whole profiles, not the 32-point shape. A script's forests (seed 0, W1-C) read
# novelty 1.5 at 0.51 in shape against a floor of 0.51 (shipped 0.42). Cross-fitted over the people
# folds, three training seeds, rows read on shared draws, every repeat on rows of its own.
# Round 21 (worst margin in floor SDs over seeds, new / training people): surrogate novelty 1.25
# within both ways in 3 of 3 (+1.4 ± 0.2 / +1.2 ± 0.4; shipped +1.6 ± 0.2 / +0.4 ± 0.1), 1.5 told
# apart from new people in 2 of 3; reach_size both told apart from the training people in 1 of 3
# (+2.8 ± 3.3, one seed +6.7: its classes already smooth at the cap, h = 3, novelty not reached).
# Not shipped: 1 stays (docs/evaluation.md round 21). The second test's forests were not run on
# these rows.
#   python run.py -m stage=ablation ablation=fpca_novelty_shape data=surrogate,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_novelty_shape   # outputs go to outputs/ablation/fpca_novelty_shape/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles a class a battery repeat reads (the battery's max_per_side); drawn once per repeat
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: novelty 1)": {model: fpca, settings: {novelty: 1.0}}
  "fpca, novelty 1.25": {model: fpca, settings: {novelty: 1.25}}
  "fpca, novelty 1.5": {model: fpca, settings: {novelty: 1.5}}
