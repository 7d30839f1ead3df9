# No tracking: python run.py logger=none
_target_: kinegen.tracking.tracker.NullTracker
