# Lightning Trainer; the training length is set by `train` (one epoch of phase batches).
_target_: lightning.Trainer
accelerator: auto
devices: 1
max_epochs: 1
num_sanity_val_steps: 0
enable_checkpointing: false
enable_model_summary: false
enable_progress_bar: true
log_every_n_steps: 10
