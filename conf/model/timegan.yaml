# TimeGAN as in the reference (Yoon et al. 2019) with the paper's sizes.
_target_: kinegen.generators.timegan.module.TimeGAN
input_size: 1
hidden_size: 28              # paper: 28 units in every network
num_layers: 3                # paper: 3-layer GRU; the supervisor has one layer fewer
cell: gru                    # gru (paper) | lstm
lr: 1.0e-3                   # Adam defaults, as the reference
gamma: 1.0
d_threshold: 0.15            # discriminator updated only while its loss exceeds this
generator_steps: 2           # generator/embedder steps per discriminator step
supervised_weight: 100.0     # 100 * sqrt(supervised loss) in the generator loss
moment_weight: 100.0         # 100 * (|std gap| + |mean gap|)
embedder_supervised_weight: 0.1
masked_losses: false         # faithful: false (padding is learned as data); true excludes padded steps
rnn_impl: auto               # auto (fused CPU kernels, cuDNN on GPU) | fused | stock: same mathematics
fused_adam: true             # torch's fused Adam: same update, one kernel per step
