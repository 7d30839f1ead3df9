"""The paper's TimeGAN (Yoon et al. 2019), one per class: the LightningModule (`module`), its
losses, crash-safe checkpoints, sampling in physical units, and the `Generator` it is trained
and sampled through (`generator`)."""
