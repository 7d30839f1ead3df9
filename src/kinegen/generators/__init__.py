"""Generators other than the paper's TimeGAN, behind one small interface (kinegen.generators.base)."""
