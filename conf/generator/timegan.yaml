# The paper's model, faithful: one TimeGAN per class from the `model` group (masked_losses=false,
# lengths copied from the real set, the paper's threshold restores each profile's length).
name: timegan
family: timegan
