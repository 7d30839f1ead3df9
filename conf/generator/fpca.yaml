# Functional PCA per class, the classical baseline to beat: peak-normalised shapes on a phase grid,
# the fewest principal components that explain `variance`, a Gaussian mixture over [scores, log
# duration, log peak] chosen by held-out likelihood (1, 2, 4, ... components, or one per person),
# rendered at each sample's own length by a cubic spline (numpy, scipy, scikit-learn; seconds to fit).
name: fpca
model:
  _target_: kinegen.generators.fpca.FPCA
  variance: 0.9999     # of the peak-normalised shapes' variance: 0.99 left person detail out (measured: 2 components, reconstructions alone told apart at 0.83)
  max_components: 16
  max_mixture: 8
  holdout: 0.2
  ridge: 1.0e-3
