# stage=ablation ablation=fpca_native_noise: the fine detail's noise modelled at the native rate.
# Every way of scattering the detail on the phase grid was told apart from new people on the
# surrogate (rounds 16-19). The residual's spectrum in Hz splits in two: shape below about 2 Hz, a
# noise plateau from 2 Hz to the 6 Hz low-pass. `new_detail_by: native` keeps a sample's own detail
# below `noise_from_hz` and draws the band above it anew: Gaussian with the training residuals'
# pooled spectrum, its level sigma(t)^2 = a + b v(t)^2 (kinegen.generators.fpca.noise).
# Cross-fitted over the people folds; three training seeds; rows read on shared draws. The first
# row is the round-19 default (pinned to new_detail_by cosine). Round 20: the surrogate within
# against new people in 3 of 3 seeds per class (+1.8 ± 0.2 floor SDs; round 19 +2.6, told apart
# in 1 of 3), near-copies of the training people in 1 of 3; the real sets keep their own detail
# (handovers the same cells, reach_size +1.1 against +1.3); forced in every class the real sets
# are told apart in 3 of 3. Shipped: the per-class row (docs/evaluation.md round 20).
#   python run.py stage=ablation ablation=fpca_native_noise data=surrogate profile=quick logger=none threads=1 evaluation.battery.jobs=2
name: fpca_native_noise   # outputs go to outputs/ablation/fpca_native_noise/ (paths.ablation)
defaults:
  - /generator@models.fpca: fpca
n: 150              # profiles drawn per class (the battery's max_per_side)
seeds: [0, 1, 2]    # training seeds of every row
crossfit: true      # each row and seed also fitted without each people fold (the new-people way over every person)
rows:               # name -> a model of `models` and its settings (generator.model overrides)
  "fpca (shipped: own or cosine signs)": {model: fpca, settings: {new_detail_by: cosine}}
  "fpca, own or native-rate noise (chosen per class)": {model: fpca, settings: {new_detail_by: native}}
  "fpca, native-rate noise in every class": {model: fpca, settings: {detail_signs: true, new_detail_by: native}}
