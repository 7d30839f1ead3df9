"""Models: the TimeGAN per class and its recurrent building blocks."""
