"""What the shape-and-duration generators (flow, diffusion) share: profiles as network inputs, the
duration model, the U-Net, and the generator around a denoising module."""
