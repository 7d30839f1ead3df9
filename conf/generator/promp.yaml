# Probabilistic movement primitives: radial-basis weights of the speed shape on normalised phase,
# one Gaussian per class over [weights, log duration, log travelled distance] (numpy).
name: promp
model:
  _target_: kinegen.generators.promp.ProMP
  n_basis: 12
  width: 0.06
