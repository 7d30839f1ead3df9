"""Tracking: MLflow runs (or none), kept apart from the computing code."""
