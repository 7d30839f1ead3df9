"""The fused CPU path computes what nn.GRU/nn.LSTM compute: outputs and every gradient."""

import pytest
import torch
from torch import nn

from kinegen.nn.fused_rnn import available, fused_forward, use_fused
from kinegen.nn.recurrent import RecurrentNet

pytestmark = pytest.mark.skipif(not available(), reason="no C compiler for the fused kernels")
TOL = {torch.float64: 1e-5, torch.float32: 1e-4}


def _grads(module, x, fused: bool):
    y = fused_forward(module, x) if fused else module(x)[0]
    g = torch.linspace(-1, 1, y.numel(), dtype=y.dtype).view_as(y)
    return [y, *torch.autograd.grad(y, [x, *module.parameters()], g)]


def _rel(a, b):
    return ((a - b).abs().max() / b.abs().max().clamp_min(1e-12)).item()


@pytest.mark.parametrize("cell", [nn.GRU, nn.LSTM])
@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_outputs_and_gradients_match_stock(cell, dtype, seed):
    gen = torch.Generator().manual_seed(seed)
    batch, steps = int(torch.randint(1, 9, (1,), generator=gen)), int(torch.randint(2, 40, (1,), generator=gen))
    inputs, hidden, layers = int(torch.randint(1, 4, (1,), generator=gen)), 28, 3
    torch.manual_seed(seed)
    module = cell(inputs, hidden, layers, batch_first=True).to(dtype)
    x = torch.randn(batch, steps, inputs, dtype=dtype, generator=gen).requires_grad_()
    for fused, stock in zip(_grads(module, x, True), _grads(module, x, False)):
        assert _rel(fused, stock) <= TOL[dtype]


def test_recurrent_net_paths_agree_and_share_parameters():
    torch.manual_seed(0)
    net = RecurrentNet(1, 28, 28, 3, impl="stock")
    x = torch.rand(5, 17, 1)
    stock = net(x)
    net.impl = "fused"
    assert torch.allclose(net(x), stock, atol=1e-5)
    assert set(net.state_dict()) == set(RecurrentNet(1, 28, 28, 3, impl="fused").state_dict())


@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
@pytest.mark.parametrize("hidden,outputs,sigmoid", [(28, 28, True), (28, 1, False), (5, 3, True), (64, 40, False)])
def test_read_out_head_matches_linear_and_sigmoid(dtype, hidden, outputs, sigmoid):
    """LinearHead on time-major states = nn.Linear (+ sigmoid), outputs and all three gradients,
    with the incoming gradient in a transposed (batch-first) layout as the nets' losses give it."""
    from kinegen.nn.fused_rnn import LinearHead
    gen = torch.Generator().manual_seed(outputs)
    T, B = 13, 7  # T * B = 91 rows: not a multiple of any block size
    states = torch.randn(T, B, hidden, dtype=dtype, generator=gen).requires_grad_()
    linear = nn.Linear(hidden, outputs).to(dtype)
    g = torch.randn(B, T, outputs, dtype=dtype, generator=gen).transpose(0, 1)  # non-contiguous
    ref = linear(states)
    ref = torch.sigmoid(ref) if sigmoid else ref
    out = LinearHead.apply(states, linear.weight, linear.bias, sigmoid)
    assert _rel(out, ref) <= TOL[dtype]
    params = [states, linear.weight, linear.bias]
    for fused, stock in zip(torch.autograd.grad((out * g).sum(), params), torch.autograd.grad((ref * g).sum(), params)):
        assert _rel(fused, stock) <= TOL[dtype]


@pytest.mark.parametrize("sigmoid", [True, False])
def test_recurrent_net_gradients_agree_between_paths(sigmoid):
    torch.manual_seed(1)
    net = RecurrentNet(2, 28, 3, 2, sigmoid=sigmoid, impl="stock").double()
    x = torch.randn(4, 9, 2, dtype=torch.float64)
    grads = {}
    for impl in ("stock", "fused"):
        net.impl = impl
        y = net(x)
        grads[impl] = [y, *torch.autograd.grad(y.square().sum(), list(net.parameters()))]
    for fused, stock in zip(grads["fused"], grads["stock"]):
        assert _rel(fused, stock) <= 1e-5


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_no_grad_forward_saves_nothing_and_computes_the_same(cell, monkeypatch):
    """Under no_grad the kernels get no buffers for saved gates (parameters still 'need' grad
    inside an autograd Function), and the outputs are the same bytes."""
    from kinegen.nn import fused_rnn
    torch.manual_seed(2)
    net = RecurrentNet(1, 28, 28, 2, cell=cell, impl="fused")
    x = torch.rand(3, 11, 1)
    with_grad = net(x)
    pointers = []
    kernel = fused_rnn._kernel

    def spy(name, dtype, hidden):
        fn = kernel(name, dtype, hidden)
        return (lambda *args: (pointers.append(args), fn(*args))[1]) if name.endswith("forward") else fn
    monkeypatch.setattr(fused_rnn, "_kernel", spy)
    with torch.no_grad():
        without = net(x)
    gate_args = {"gru_forward": slice(12, 14), "lstm_forward": slice(14, 15)}[f"{cell}_forward"]
    layers = [args for args in pointers if len(args) > 10]
    assert len(layers) == 2 and all(arg is None for args in layers for arg in args[gate_args])
    assert torch.equal(with_grad, without)


def test_non_cpu_tensors_take_the_stock_path():
    assert use_fused("auto", torch.empty(1, 2, 3)) and not use_fused("auto", torch.empty(1, 2, 3, device="meta"))
    assert not use_fused("stock", torch.empty(1, 2, 3))


@pytest.mark.parametrize("cell,layer", [(nn.GRU, "gru"), (nn.LSTM, "lstm")])
@pytest.mark.parametrize("dtype", [torch.float64, torch.float32])
@pytest.mark.parametrize("hidden,inputs", [(5, 1), (28, 28), (64, 3)])
def test_model_groups_and_lengths_match_stock_per_sequence(cell, layer, dtype, hidden, inputs):
    """K models x Bg sequences of random lengths: each valid prefix as stock computes it alone."""
    from kinegen.nn.fused_rnn import GRULayer, LSTMLayer
    gen = torch.Generator().manual_seed(hidden)
    K, Bg, T = 2, 5, 19
    modules = [cell(inputs, hidden).to(dtype) for _ in range(K)]
    x = torch.randn(T, K * Bg, inputs, dtype=dtype, generator=gen).requires_grad_()
    lengths = torch.randint(1, T + 1, (K * Bg,), generator=gen)
    weights = [torch.stack([getattr(m, f"{n}_l0") for m in modules]).detach().requires_grad_()
               for n in ("weight_ih", "weight_hh", "bias_ih", "bias_hh")]
    zeros = x.new_zeros(K * Bg, hidden)
    args = (x, zeros, *weights, lengths) if layer == "gru" else (x, zeros, zeros, *weights, lengths)
    out = (GRULayer if layer == "gru" else LSTMLayer).apply(*args)
    out = out if layer == "gru" else out[0]
    g = torch.randn(out.shape, dtype=dtype, generator=gen)
    fused = torch.autograd.grad((out * g).sum(), [x, *weights])
    for b in range(K * Bg):
        k, n = b // Bg, int(lengths[b])
        ref = modules[k](x[:n, b:b + 1])[0]
        assert _rel(out[:n, b:b + 1], ref) <= TOL[dtype]
        assert out[n:, b].abs().max() == 0 if n < T else True
    loss = sum((modules[b // Bg](x[:int(lengths[b]), b:b + 1])[0] * g[:int(lengths[b]), b:b + 1]).sum()
               for b in range(K * Bg))
    stock = torch.autograd.grad(loss, [x, *[p for m in modules for p in m.parameters()]])
    assert _rel(fused[0], stock[0]) <= TOL[dtype]
    per_model = [stock[1 + 4 * k:5 + 4 * k] for k in range(K)]
    for i in range(4):
        assert _rel(fused[1 + i], torch.stack([grads[i] for grads in per_model])) <= TOL[dtype]


@pytest.mark.parametrize("layer", ["gru", "lstm"])
def test_threaded_model_groups_give_the_same_bytes(monkeypatch, layer):
    """Groups split over threads compute exactly what one thread computes."""
    from kinegen.nn import fused_rnn
    gen = torch.Generator().manual_seed(3)
    K, Bg, T, H = 3, 4, 11, 28
    g = 3 if layer == "gru" else 4
    x = torch.randn(T, K * Bg, 2, generator=gen).requires_grad_()
    weights = [torch.randn(K, g * H, 2, generator=gen), torch.randn(K, g * H, H, generator=gen),
               torch.randn(K, g * H, generator=gen), torch.randn(K, g * H, generator=gen)]
    weights = [w.mul(0.2).requires_grad_() for w in weights]
    lengths = torch.randint(1, T + 1, (K * Bg,), generator=gen)
    zeros = x.new_zeros(K * Bg, H)

    def run():
        fn = fused_rnn.GRULayer if layer == "gru" else fused_rnn.LSTMLayer
        out = fn.apply(x, zeros, *weights, lengths) if layer == "gru" else fn.apply(x, zeros, zeros, *weights, lengths)[0]
        return [out, *torch.autograd.grad(out.square().sum(), [x, *weights])]

    single = run()
    monkeypatch.setattr(fused_rnn, "PARALLEL_WORK", 0)
    monkeypatch.setattr(fused_rnn, "POSIX_PARALLEL_WORK", 0)
    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        assert fused_rnn._threads(K, T, K * Bg, H) == 2
        parallel = run()
    finally:
        torch.set_num_threads(threads)
    for a, b in zip(single, parallel):
        assert torch.equal(a, b)


@pytest.mark.parametrize("layer", ["gru", "lstm"])
def test_streamed_calls_and_last_state_mode_match_small_calls(layer):
    """A call whose saved arrays pass the kernels' streaming size (4 MB of gates) computes what
    per-model calls below it compute, and last-state mode (only each sequence's last valid state
    returned, its gradient injected in the kernel) equals picking those states from all outputs."""
    from kinegen.nn.fused_rnn import GRULayer, LSTMLayer
    gen = torch.Generator().manual_seed(5)
    K, Bg, T, H, I = 2, 64, 48, 64, 3
    gates = (3 if layer == "gru" else 4) * H
    assert T * K * Bg * gates * 4 >= 4 << 20 > T * Bg * gates * 4  # streamed together, not alone
    x = torch.randn(T, K * Bg, I, generator=gen).requires_grad_()
    weights = [w.mul(0.3).requires_grad_() for w in (torch.randn(K, gates, I, generator=gen),
               torch.randn(K, gates, H, generator=gen), torch.randn(K, gates, generator=gen),
               torch.randn(K, gates, generator=gen))]
    lengths = torch.randint(1, T + 1, (K * Bg,), generator=gen)
    g = torch.randn(K * Bg, H, generator=gen)

    def run(xs, ws, lens, last):
        zeros = xs.new_zeros(xs.shape[1], H)
        if layer == "gru":
            return GRULayer.apply(xs, zeros, *ws, lens, last)
        return LSTMLayer.apply(xs, zeros, zeros, *ws, lens, last)[0]

    def picked(out, lens):
        return out[lens - 1, torch.arange(out.shape[1])]

    def grads(states):
        return [states, *torch.autograd.grad((states * g).sum(), [x, *weights])]

    streamed_last = grads(run(x, weights, lengths, True))
    streamed_all = grads(picked(run(x, weights, lengths, False), lengths))
    rows = [slice(k * Bg, (k + 1) * Bg) for k in range(K)]
    small = grads(torch.cat([picked(run(x[:, r], [w[k:k + 1] for w in weights], lengths[r], False), lengths[r])
                             for k, r in enumerate(rows)]))
    for a, b, c in zip(streamed_last, streamed_all, small):
        assert _rel(a, c) <= 1e-5 and _rel(b, c) <= 1e-5


@pytest.mark.parametrize("layer", ["gru", "lstm"])
def test_threads_over_one_models_blocks_match_one_thread(monkeypatch, layer):
    """One model (a TimeGAN layer) on two threads: its blocks split over them, each block adding
    weight gradients in its own accumulator, summed in block order. Outputs and gradients are the
    same bytes as on one thread (a seed gives one result whatever `threads` is), and match stock."""
    from kinegen.nn import fused_rnn
    if not fused_rnn.OPENMP:
        pytest.skip("block threads need PyTorch's OpenMP runtime")
    torch.manual_seed(4)
    module = (nn.GRU if layer == "gru" else nn.LSTM)(28, 28, 2, batch_first=True).double()
    x = torch.randn(23, 9, 28, dtype=torch.float64).requires_grad_()  # 23 sequences: several blocks

    def run():
        y = fused_forward(module, x)
        return [y, *torch.autograd.grad(y.square().sum(), [x, *module.parameters()])]

    single = run()
    monkeypatch.setattr(fused_rnn, "PARALLEL_WORK", 0)
    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        assert fused_rnn._threads(1, 9, 23, 28) == 2
        parallel = run()
    finally:
        torch.set_num_threads(threads)
    y = module(x)[0]
    stock = [y, *torch.autograd.grad(y.square().sum(), [x, *module.parameters()])]
    for a, b, c in zip(single, parallel, stock):
        assert torch.equal(a, b) and _rel(b, c) <= 1e-5


def test_retaining_freed_memory_is_idempotent_on_glibc():
    import platform

    from kinegen.nn.allocator import retain_freed_memory
    if platform.libc_ver()[0] != "glibc":
        pytest.skip("mallopt is glibc's")
    assert retain_freed_memory() and retain_freed_memory()


def test_a_failing_compiler_falls_back_to_the_stock_path(monkeypatch, tmp_path, caplog):
    from kinegen.nn import fused_rnn
    monkeypatch.setenv("CC", "false")  # a "compiler" that always fails
    monkeypatch.setenv("KINEGEN_CACHE", str(tmp_path))
    fused_rnn.library.cache_clear()
    try:
        assert fused_rnn.library(28) is None and "building fused RNN kernels failed" in caplog.text
        x = torch.rand(2, 5, 1)
        assert not use_fused("auto", x)
        with pytest.raises(RuntimeError, match="could not be built"):
            use_fused("fused", x)
        net = RecurrentNet(1, 28, 28, 2, impl="auto")
        assert net(x).shape == (2, 5, 28)  # the stock modules ran
    finally:
        fused_rnn.library.cache_clear()
    assert list(tmp_path.iterdir()) == []  # nothing half-built left behind
