# stage=ablation ablation=fpca_drawn_novelty: where a class's fine detail is drawn anew (the
# surrogate's classes; the real sets keep their own, so there the rows are one and the same model),
# fpca's smoothing chosen again with novelty measured elsewhere than among whole profiles
# (`drawn_novelty_space`): the second test (stage=independent, round 21) read the surrogate's samples
# nearer the trials fitted than a real half in every class (random forests, shape and DCT features,
# about 0.06 below the floor's mean), the smoothing having been chosen with each sample's own detail,
# which the new detail then replaces. Cross-fitted over the people folds, three training seeds,
# rows read on shared draws, every repeat on rows of its own, and the second test's forests on every
# row and seed (forest_draws).
# Round 22 (worst margin in floor SDs over seeds, new / training people; forests: mean gap to the
# floor over 24 class x feature x seed readings): same +1.6 ± 0.2 / +0.4 ± 0.1, within 3 of 3,
# forests -0.061; shape_features +1.6 ± 0.3 / +1.4 ± 0.3, within 2 of 3 (a class that kept its own
# detail read nearer on other draws), -0.016; coarse +2.0 ± 0.2 / +1.4 ± 0.2, within 3 of 3, -0.021:
# shipped. The careful classes' DCT forests stay below their floors (0.41-0.47 against 0.50-0.55).
#   python run.py stage=ablation ablation=fpca_drawn_novelty data=surrogate profile=quick logger=none threads=1
name: fpca_drawn_novelty   # outputs go to outputs/ablation/fpca_drawn_novelty/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles a class a battery repeat reads (the battery's max_per_side); drawn once per repeat
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
forest_draws: 5     # the second test's random forests on every row and seed, 5 draws per class
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: as novelty_space, among profiles)": {model: fpca, settings: {drawn_novelty_space: same}}
  "fpca, drawn detail: among shape features": {model: fpca, settings: {drawn_novelty_space: shape_features}}
  "fpca, drawn detail: among coarse columns": {model: fpca, settings: {drawn_novelty_space: coarse}}
