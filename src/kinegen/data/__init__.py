"""Data: surrogate recordings, readers of real recordings, preprocessing, the processed dataset."""
