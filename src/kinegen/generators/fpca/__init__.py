"""Functional PCA with a density over each trial's scores: the classical baseline to beat."""

from kinegen.generators.fpca.generator import FPCA

__all__ = ["FPCA"]
