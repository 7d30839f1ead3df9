# stage=ablation ablation=fpca_disjoint_draws: fpca's shipped row and coarse 0.99 (round 20's one row
# within both ways on the surrogate in 3 of 3, told apart from reach_size's new people in 1 of 3)
# read again with every battery repeat on rows of its own (`evaluation.battery.synthetic_draws:
# disjoint`, round 21), where rounds 11-20 read five subsamples of one set per fold and seed: one
# realisation of each set, so an interval blind to the generator's own sampling. The same fits as
# ablation=fpca_native_noise's per-class row and fpca_native_coarse's coarse row (same settings
# and seeds); cross-fitted over the people folds; three training seeds; rows read on shared draws.
# Round 21 (docs/evaluation.md), worst margin in floor SDs over seeds, new / training people: the
# shipped row within both ways in 3 of 3 seeds on every dataset (surrogate +1.6 ± 0.2 / +0.4 ± 0.1,
# no near-copies, where the same fits read near-copies in 1 of 3 from one set; reach_size +1.2 ± 0.3
# / +0.9 ± 0.5; handovers +0.3 ± 0.1 / +0.9 ± 0.5); coarse 0.99 within on the surrogate and
# reach_size in 3 of 3 (its reach_size miss of round 20 gone) but told apart from handovers'
# training people in 1 of 3 (+2.4 ± 0.5): the shipped 0.9 stays.
#   python run.py stage=ablation ablation=fpca_disjoint_draws data=handovers profile=quick logger=none threads=1 evaluation.battery.jobs=1
#   python run.py -m stage=ablation ablation=fpca_disjoint_draws data=surrogate,reach_size profile=quick logger=none hydra/launcher=joblib hydra.launcher.n_jobs=2 threads=1
name: fpca_disjoint_draws   # outputs go to outputs/ablation/fpca_disjoint_draws/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles a class a battery repeat reads (the battery's max_per_side); drawn once per repeat
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or native-rate noise per class)": {model: fpca, settings: {new_detail_by: native}}
  "fpca, coarse 0.99": {model: fpca, settings: {new_detail_by: native, coarse: 0.99}}
