"""Fast recurrent layers shared by the TimeGAN and the evaluation's classifiers: fused CPU kernels
(`kernels/`, built at first use), the layers over them (`fused_rnn`), a recurrent network
(`recurrent`), an allocator setting and a Trainer-free step runner for benchmarks and tests."""
