# The textbook baseline of human reaching: minimum-jerk speed profiles, per class a Gaussian over
# (log duration, log travelled distance, logit of the peak's position); asymmetric: the peak sits
# where the fitted split puts it (false: always mid-movement, the symmetric textbook profile).
name: minjerk
model:
  _target_: kinegen.generators.minjerk.MinimumJerk
  asymmetric: true
  segment_fraction: ${data.preprocessing.peak_fraction}
  warp: smooth        # smooth (a power warp: no jerk jump at the peak) | piecewise (the first design)
