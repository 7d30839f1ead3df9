"""Entry-point stages (`stage=...`): prepare the data, train one class's TimeGAN."""
