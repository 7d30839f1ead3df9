"""Evaluation: the study's three analyses (distribution, discriminating power, features) and TimeGAN's scores."""
