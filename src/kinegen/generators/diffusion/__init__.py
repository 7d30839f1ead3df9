"""A denoising diffusion model of profile shapes: the flow's own kind, for comparison."""
