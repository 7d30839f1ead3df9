"""Conditional flow matching: one model for every class, conditioned on the object's properties."""
