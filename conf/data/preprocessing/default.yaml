# Per-trial chain (kinegen.data.preprocessing.Preprocessing).
_target_: kinegen.data.preprocessing.Preprocessing
max_gap_s: 0.1        # longest dropout filled by interpolation; longer gaps reject the trial
lowpass_hz: 6.0       # zero-phase Butterworth on positions before differentiation
filter_order: 4
fs: 22.0              # the study's sampling rate
peak_fraction: 0.05   # segment where the speed crosses 5 % of its peak
min_length: 8         # samples at 22 Hz; shorter trials are rejected
