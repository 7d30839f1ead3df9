# Functional PCA per class, the classical baseline to beat: peak-normalised shapes on a phase grid,
# the fewest principal components that explain `variance`, and a density over [scores, log
# duration, log peak] that keeps the people (numpy, scipy, scikit-learn; seconds to fit); a sample
# rendered at its own length by a cubic spline through the grid. kinegen.generators.fpca.
name: fpca
model:
  _target_: kinegen.generators.fpca.FPCA
  grid: auto           # auto: as many phases as the longest training trial has samples | an integer (64: the first design; the surrogate's careful trials, to 133 samples, were then told apart by their reconstructions alone)
  variance: 1.0        # of the peak-normalised shapes' variance (1: every component, so a sample's fine detail is all its source trial's; 0.9999, the first local design, was worse on every dataset over 3 seeds: ablation=fpca_basis; 0.99 left person detail out: 2 components, reconstructions told apart at 0.83)
  max_components: 512  # at most (the grid's size bounds it: the surrogate keeps 45-133; at 99.99 % it kept 21-51; 16 left its reconstructions told apart at native rate, 0.63-0.89)
  density: local       # local: a smoothed bootstrap with local covariances within each person | mixture: a Gaussian mixture chosen by held-out likelihood (the first design)
  coarse: 0.9          # local: the components explaining this share of the shape variance are smoothed; the rest (fine detail) are the source trial's own (0.99, the first local design: level within the seed spread on every dataset, ablation=fpca_detail, fpca_radius; 1.0: noise in every component, measured worse: native-rate AUC 0.91-1.00)
  source_duration: false  # local: true keeps a sample at its source trial's duration, so its fine detail keeps the sample spacing it was recorded at (false: the duration moves with the coarse shape, and the detail is stretched with it; ablation=fpca_detail)
  neighbours: auto     # local: the nearest trials of the same person that shape a trial's noise: auto (5, 10, 20, 40 or 80: of those whose samples reach `novelty` on the inner split, the most precise) | an integer
  match_radius: true   # local, auto: the inner split's model (half the trials) takes k times its share of them, meant to make its neighbourhoods as wide as the fitted model's (false, the first design: the same k; its samples came out nearer their sources than new trials, the copying check on handovers in 2 of 3 seeds, none with true). What it does is add noise: on a toy it over-shoots the novelty (docs/evaluation.md round 8)
  neighbour_choices: [5, 10, 20, 40, 80]  # local, neighbours auto: the k tried ([5, 10, 20, 40] in the first design: handovers took 40, the largest, in every seed)
  novelty_space: profiles  # local, auto: where the inner split measures how new samples are: profiles (the rendered profiles in m/s, zero-padded, where the battery's copying check measures) | coarse (the standardised columns that take noise: coarse scores, log duration, log peak; the detail a sample copies left out) | vectors (the first design: the standardised [scores, log duration, log peak], where a sample's fine detail is its source's, so the coarse noise had to make up all of a new trial's distance: the surrogate took h up to 2.5 and was told apart at native rate in 3 of 3 seeds; ablation=fpca_novelty)
  detail_mix: 0.0      # local: the share (in variance) of a sample's fine detail taken from a same-person neighbour of its source, the blend rescaled to the source's own roughness (0: the source's own, so a sample's detail is a copy)
  smoothing: auto      # local: auto (the least noise at which samples are as new as unseen trials of the same people, on an inner split of the training trials) | a number (times the local spread)
  shrunk: true         # local: the noise shrunk towards the neighbourhood's mean so the spread is kept (false: added, the spread widened by sqrt(1 + h^2))
  novelty: 1.0         # local, auto: the novelty ratio to reach (1: as far from the fitted trials as new trials of the same people are)
  max_mixture: 8       # mixture: most Gaussian components tried (1, 2, 4, ...) beside one per person
  holdout: 0.2         # mixture: share of the class's trials that choose it by their likelihood
  ridge: 1.0e-3        # added to every covariance (standardised units)
