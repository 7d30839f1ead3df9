"""Fused GRU/LSTM layers for the CPU: the same mathematics as nn.GRU/nn.LSTM, far fewer ops.

Why: on a CPU, autograd runs a small recurrent net as thousands of tiny operations and the time
goes to per-operation overhead. Here each layer is one autograd Function whose forward and
backward are each one call into a C kernel (kernels/recurrent.c: input projection, recurrence,
gates, and all gradients), compiled with the system C compiler at first use, once per hidden
size, and cached. Parameters are those of the stock module, so the two paths are
interchangeable; on CUDA the stock (cuDNN) path is always used.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import platform
import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import torch
from torch import nn

log = logging.getLogger(__name__)
KERNELS = Path(__file__).with_name("kernels")
SOURCE = KERNELS / "recurrent.c"
COMPILE = ["-O3", "-march=native", "-ffast-math", "-fPIC", "-pthread"]


def _torch_openmp() -> list[str]:
    """-fopenmp when PyTorch's OpenMP runtime is GNU libgomp (else ours would be a second runtime).

    The kernels' libgomp.so.1 then resolves to the copy PyTorch loaded, whose workers are awake
    after any torch op; threads of our own competed with them for the cores while they spin
    (measured: a bank of 10 lost a third of its step).
    """
    try:
        return ["-fopenmp"] if "libgomp" in Path("/proc/self/maps").read_text() else []
    except OSError:
        return []


OPENMP = _torch_openmp()


def _cache_dir() -> Path:
    return Path(os.environ.get("KINEGEN_CACHE", Path.home() / ".cache" / "kinegen"))


def _cpu_signature() -> str:
    try:
        flags = next(l for l in Path("/proc/cpuinfo").read_text().splitlines() if l.startswith("flags"))
    except (OSError, StopIteration):
        flags = ""
    return platform.machine() + platform.processor() + flags


@lru_cache(maxsize=None)
def build_signature() -> dict[str, str]:
    """What the kernels' bytes depend on besides the inputs: the CPU they were built for
    (-march=native, -ffast-math) and the build flags. In the training key and summary.json, so a
    run on another CPU is not taken for the same result."""
    return {"cpu": hashlib.sha256(_cpu_signature().encode()).hexdigest()[:12], "compile": " ".join(COMPILE + OPENMP),
            "torch": torch.__version__}


@lru_cache(maxsize=None)
def library(hidden: int = 28) -> ctypes.CDLL | None:
    """The kernels for one hidden size, built once per source/CPU/size; None if no compiler works.

    The hidden size is a compile-time constant so that the register tiles have fixed sizes.
    """
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        log.warning("no C compiler found: fused RNN kernels unavailable, using stock PyTorch RNNs")
        return None
    flags = [*COMPILE, f"-DHIDDEN={int(hidden)}"]
    sources = b"".join(p.read_bytes() for p in sorted(KERNELS.glob("recurrent*")))
    key = hashlib.sha256(sources + " ".join(flags + OPENMP).encode() + _cpu_signature().encode()).hexdigest()[:16]
    target = _cache_dir() / f"recurrent-h{hidden}-{key}.so"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
            obj, lib = Path(tmp) / "recurrent.o", Path(tmp) / "recurrent.so"
            # With OpenMP the kernels run on PyTorch's own thread pool; without, on POSIX threads.
            for threading in ([OPENMP, []] if OPENMP else [[]]):
                try:
                    # -ffast-math only when compiling: linking with it would switch the whole
                    # process to flush-to-zero (crtfastmath).
                    subprocess.run([cc, *flags, *threading, f"-I{KERNELS}", "-c", str(SOURCE), "-o", str(obj)],
                                   check=True, capture_output=True)
                    subprocess.run([cc, "-shared", str(obj), "-o", str(lib), "-lm", "-pthread", *threading],
                                   check=True, capture_output=True)
                    break
                except (OSError, subprocess.CalledProcessError) as exc:
                    err = (getattr(exc, "stderr", b"") or b"").decode()[:300] or str(exc)
            else:
                log.warning("building fused RNN kernels failed (%s): using stock RNNs", err)
                return None
            os.replace(lib, target)
    return ctypes.CDLL(str(target))


def available(hidden: int = 28) -> bool:
    return library(hidden) is not None


def _ptr(t: torch.Tensor | None) -> int | None:
    return None if t is None else t.data_ptr()


def _lengths(lengths: torch.Tensor | None) -> torch.Tensor | None:
    return None if lengths is None else lengths.to(torch.int32).contiguous()


# Each kernel's arguments: leading ints (sizes), pointers, trailing ints (the thread count).
SIGNATURES = {"gru_forward": (5, 10, 1), "gru_backward": (5, 17, 1), "lstm_forward": (5, 11, 1),
              "lstm_backward": (5, 19, 1), "head_forward": (4, 4, 0), "head_backward": (7, 7, 0)}
PARALLEL_WORK = 1 << 14  # T * B * H below which one thread is faster (measured; a TimeGAN layer: 55k)
POSIX_PARALLEL_WORK = 1 << 20  # the same without OpenMP, where each call starts its threads


def _threads(K: int, T: int, B: int, H: int) -> int:
    """Threads for one call: PyTorch's count, over model groups or one group's blocks (see kernels).

    Without OpenMP the kernels start POSIX threads per call, over model groups only.
    """
    if not OPENMP:
        return torch.get_num_threads() if K > 1 and T * B * H >= POSIX_PARALLEL_WORK else 1
    return torch.get_num_threads() if T * B * H >= PARALLEL_WORK else 1


@lru_cache(maxsize=None)
def _kernel(name: str, dtype: torch.dtype, hidden: int):
    suffix = {torch.float32: "f32", torch.float64: "f64"}.get(dtype)
    if suffix is None:
        raise TypeError(f"fused RNN supports float32 and float64, not {dtype}")
    lib = library(hidden)
    if lib is None:
        raise RuntimeError(f"the fused RNN kernels for hidden size {hidden} could not be built (see log)")
    fn = getattr(lib, f"{name}_{suffix}")
    sizes, pointers, trailing = SIGNATURES[name]
    # Declared argument types: ctypes converts plain ints/None itself, no wrapper objects per call.
    fn.argtypes = [ctypes.c_int] * sizes + [ctypes.c_void_p] * pointers + [ctypes.c_int] * trailing
    fn.restype = None
    return fn


def _to_groups(t: torch.Tensor, groups: int) -> torch.Tensor:
    """(T, K*Bg, X) time-major -> (K, T*Bg, X): one matrix per independent model."""
    T, B, X = t.shape
    return t.view(T, groups, B // groups, X).transpose(0, 1).reshape(groups, T * (B // groups), X)


def _from_groups(t: torch.Tensor, steps: int) -> torch.Tensor:
    """Inverse of _to_groups."""
    K, TB, X = t.shape
    return t.view(K, steps, TB // steps, X).transpose(0, 1).reshape(steps, K * (TB // steps), X)


def _weights(*tensors: torch.Tensor) -> list[torch.Tensor]:
    return [t.contiguous() for t in tensors]


def _groups(w_hh: torch.Tensor) -> tuple[int, int, int]:
    """(K, G, H) of stacked (K, G, H) weights, or K = 1 for one model's own (G, H) parameter."""
    return (w_hh.shape[0], *w_hh.shape[1:]) if w_hh.dim() == 3 else (1, *w_hh.shape)


def last_states(out: torch.Tensor, lengths: torch.Tensor | None) -> torch.Tensor:
    """Each sequence's state (N, H) at its last valid step of out (T, N, H); the last step without lengths."""
    if lengths is None:
        return out[-1].clone()
    rows = torch.arange(out.shape[1], device=out.device)
    return out[(lengths.long() - 1).clamp_min(0), rows]


def _input_grad(dgi: torch.Tensor | None, dx: torch.Tensor | None, w_ih: torch.Tensor, K: int, steps: int):
    """dx as the kernel computed it, or from the gate gradients dgi (one bmm)."""
    if dgi is None:
        return dx
    w = w_ih.view(K, -1, w_ih.shape[-1])
    return _from_groups(torch.bmm(_to_groups(dgi, K), w), steps)


def _grad_buffers(ctx, x: torch.Tensor, w_ih: torch.Tensor, H: int):
    """dx (kernel-computed when the input width equals H) or dgi for the bmm fallback."""
    T, B, I = x.shape
    G = w_ih.shape[-2]
    if not ctx.needs_input_grad[0]:
        return None, None
    return (x.new_empty(T, B, I), None) if I == H else (None, x.new_empty(T, B, G))


class GRULayer(torch.autograd.Function):
    """One GRU layer for K independent models at once.

    x: (T, K*Bg, I) time-major, h0: (K*Bg, H); weights stacked per model: w_ih (K, 3H, I),
    w_hh (K, 3H, H), biases (K, 3H), or one model's own parameters (3H, I), (3H, H), (3H,) for
    K = 1 (no reshaping nodes in the graph). Returns all outputs (T, K*Bg, H). With `lengths` (K*Bg,),
    steps past each length are skipped (zero outputs, no gradient). With `last`, returns only each
    sequence's last valid state (K*Bg, H), and the backward needs no dense output gradient.
    `grad=False` saves no gates (gru_layer passes the grad mode).
    """

    @staticmethod
    def forward(ctx, x, h0, w_ih, w_hh, b_ih, b_hh, lengths=None, last=False, grad=True):
        T, B, I = x.shape
        K, G, H = _groups(w_hh)
        x, h0, w_ih, w_hh, b_ih, b_hh = _weights(x, h0, w_ih, w_hh, b_ih, b_hh)
        lengths = _lengths(lengths)
        out = x.new_empty(T, B, H)
        # Saved gates only when a backward pass can follow (`grad`: False under no_grad, e.g. generation).
        saving = grad and any(ctx.needs_input_grad)
        gates, ghn = (x.new_empty(T, B, G), x.new_empty(T, B, H)) if saving else (None, None)
        _kernel("gru_forward", x.dtype, H)(T, B, B // K, I, H, _ptr(x), _ptr(w_ih), _ptr(b_ih), _ptr(w_hh),
                                           _ptr(b_hh), _ptr(h0), _ptr(out), _ptr(gates), _ptr(ghn),
                                           _ptr(lengths), _threads(K, T, B, H))
        ctx.save_for_backward(x, h0, w_ih, w_hh, out, gates, ghn, lengths)
        ctx.last = last
        return last_states(out, lengths) if last else out

    @staticmethod
    def backward(ctx, dout):
        x, h0, w_ih, w_hh, out, gates, ghn, lengths = ctx.saved_tensors
        T, B, I = x.shape
        K, G, H = _groups(w_hh)
        dout = dout.contiguous()
        dx, dgi = _grad_buffers(ctx, x, w_ih, H)
        dh0, dw_ih, dw_hh = x.new_empty(B, H), torch.empty_like(w_ih), torch.empty_like(w_hh)
        db_ih, db_hh = x.new_empty(w_hh.shape[:-1]), x.new_empty(w_hh.shape[:-1])  # bias shapes
        dout, dlast = (None, dout) if ctx.last else (dout, None)
        _kernel("gru_backward", x.dtype, H)(T, B, B // K, I, H, _ptr(dout), _ptr(dlast), _ptr(x), _ptr(h0),
                                            _ptr(w_ih), _ptr(w_hh), _ptr(out), _ptr(gates), _ptr(ghn), _ptr(lengths),
                                            _ptr(dx), _ptr(dgi), _ptr(dh0), _ptr(dw_ih), _ptr(dw_hh),
                                            _ptr(db_ih), _ptr(db_hh), _threads(K, T, B, H))
        return _input_grad(dgi, dx, w_ih, K, T), dh0, dw_ih, dw_hh, db_ih, db_hh, None, None, None


class LSTMLayer(torch.autograd.Function):
    """One LSTM layer for K independent models at once (layouts as GRULayer, 4H gates).

    Returns outputs (zero past each length; with `last`, each sequence's last valid state only, as
    GRULayer) and cell states (T, K*Bg, H; unspecified past each length); gradients flow through
    the outputs only.
    """

    @staticmethod
    def forward(ctx, x, h0, c0, w_ih, w_hh, b_ih, b_hh, lengths=None, last=False, grad=True):
        T, B, I = x.shape
        K, G, H = _groups(w_hh)
        x, h0, c0, w_ih, w_hh, b_ih, b_hh = _weights(x, h0, c0, w_ih, w_hh, b_ih, b_hh)
        lengths = _lengths(lengths)
        out, cell = x.new_empty(T, B, H), x.new_empty(T, B, H)
        gates = x.new_empty(T, B, G) if grad and any(ctx.needs_input_grad) else None
        _kernel("lstm_forward", x.dtype, H)(T, B, B // K, I, H, _ptr(x), _ptr(w_ih), _ptr(b_ih), _ptr(w_hh),
                                            _ptr(b_hh), _ptr(h0), _ptr(c0), _ptr(out), _ptr(cell),
                                            _ptr(gates), _ptr(lengths), _threads(K, T, B, H))
        ctx.save_for_backward(x, h0, c0, w_ih, w_hh, out, cell, gates, lengths)
        ctx.mark_non_differentiable(cell)
        ctx.set_materialize_grads(False)  # no (T, B, H) zeros built for the cell states' gradient
        ctx.last = last
        return (last_states(out, lengths) if last else out), cell

    @staticmethod
    def backward(ctx, dout, _dcell):
        if dout is None:  # the outputs were not used: no gradient for anything
            return (None,) * 10
        x, h0, c0, w_ih, w_hh, out, cell, gates, lengths = ctx.saved_tensors
        T, B, I = x.shape
        K, G, H = _groups(w_hh)
        dout = dout.contiguous()
        dx, dgi = _grad_buffers(ctx, x, w_ih, H)
        dh0, dc0 = x.new_empty(B, H), x.new_empty(B, H)
        dw_ih, dw_hh = torch.empty_like(w_ih), torch.empty_like(w_hh)
        db_ih, db_hh = x.new_empty(w_hh.shape[:-1]), x.new_empty(w_hh.shape[:-1])  # bias shapes
        dout, dlast = (None, dout) if ctx.last else (dout, None)
        _kernel("lstm_backward", x.dtype, H)(T, B, B // K, I, H, _ptr(dout), _ptr(dlast), _ptr(x), _ptr(h0),
                                             _ptr(c0), _ptr(w_ih), _ptr(w_hh), _ptr(out), _ptr(cell), _ptr(gates),
                                             _ptr(lengths), _ptr(dx), _ptr(dgi), _ptr(dh0), _ptr(dc0),
                                             _ptr(dw_ih), _ptr(dw_hh), _ptr(db_ih), _ptr(db_hh), _threads(K, T, B, H))
        return _input_grad(dgi, dx, w_ih, K, T), dh0, dc0, dw_ih, dw_hh, db_ih, db_hh, None, None, None


class LinearHead(torch.autograd.Function):
    """A per-step read-out act(states @ weight.T + bias) of time-major states (T, B, H) in one call.

    act is the logistic sigmoid when `sigmoid`, else the identity: nn.Linear (+ torch.sigmoid) on
    every step. Why: on the nets' small states, the stock ops (addmm, sigmoid, a layout copy and
    four ops in the backward) cost more than the arithmetic; one kernel per direction does it.
    """

    @staticmethod
    def forward(ctx, states, weight, bias, sigmoid: bool):
        T, B, H = states.shape
        states, weight, bias = _weights(states, weight, bias)
        y = states.new_empty(T, B, weight.shape[0])
        _kernel("head_forward", states.dtype, H)(T * B, weight.shape[0], H, int(sigmoid), _ptr(states),
                                                 _ptr(weight), _ptr(bias), _ptr(y))
        ctx.sigmoid = sigmoid
        ctx.save_for_backward(states, weight, y)
        return y

    @staticmethod
    def backward(ctx, dy):
        states, weight, y = ctx.saved_tensors
        T, B, H = states.shape
        if dy.stride(-1) != 1:
            dy = dy.contiguous()
        dstates = torch.empty_like(states) if ctx.needs_input_grad[0] else None
        dw, db = torch.empty_like(weight), weight.new_empty(weight.shape[0])
        _kernel("head_backward", states.dtype, H)(T, B, weight.shape[0], H, int(ctx.sigmoid), dy.stride(0),
                                                  dy.stride(1), _ptr(dy), _ptr(states), _ptr(weight), _ptr(y),
                                                  _ptr(dstates), _ptr(dw), _ptr(db))
        return dstates, dw, db, None


def gru_layer(x, h0, w_ih, w_hh, b_ih, b_hh, lengths=None, last=False) -> torch.Tensor:
    """GRULayer.apply, saving nothing for a backward pass under no_grad.

    (Inside an autograd Function, needs_input_grad ignores grad mode: parameters still ask.)
    """
    return GRULayer.apply(x, h0, w_ih, w_hh, b_ih, b_hh, lengths, last, torch.is_grad_enabled())


def lstm_layer(x, h0, c0, w_ih, w_hh, b_ih, b_hh, lengths=None, last=False) -> tuple[torch.Tensor, torch.Tensor]:
    """LSTMLayer.apply, saving nothing for a backward pass under no_grad (as gru_layer)."""
    return LSTMLayer.apply(x, h0, c0, w_ih, w_hh, b_ih, b_hh, lengths, last, torch.is_grad_enabled())


def _layer_params(module: nn.RNNBase, layer: int) -> list[torch.Tensor]:
    """A stock module's layer parameters, passed as they are (one model)."""
    return [getattr(module, f"{name}_l{layer}") for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh")]


def fused_time_major(module: nn.RNNBase, seq: torch.Tensor) -> torch.Tensor:
    """States (T, B, H) of a unidirectional, biased stock GRU/LSTM `module` on time-major seq."""
    if module.bidirectional or not module.bias or module.dropout:
        raise ValueError("fused path supports unidirectional, biased RNNs without dropout")
    zeros = seq.new_zeros(seq.shape[1], module.hidden_size)
    for layer in range(module.num_layers):
        params = _layer_params(module, layer)
        if isinstance(module, nn.GRU):
            seq = gru_layer(seq, zeros, *params)
        else:
            seq, _ = lstm_layer(seq, zeros, zeros, *params)
    return seq


def fused_forward(module: nn.RNNBase, x: torch.Tensor) -> torch.Tensor:
    """Outputs of a batch-first stock GRU/LSTM `module` on x (B, T, I), via the kernels."""
    if not module.batch_first:
        raise ValueError("fused_forward expects a batch-first module")
    return fused_time_major(module, x.transpose(0, 1)).transpose(0, 1)


def use_fused(impl: str, x: torch.Tensor, hidden: int = 28) -> bool:
    """`impl`: stock | fused | auto (fused on CPU when the kernels for `hidden` build, else stock)."""
    if impl == "stock" or x.device.type != "cpu":
        return False
    if impl == "fused":
        if not available(hidden):
            raise RuntimeError(f"rnn impl=fused but the fused kernels for hidden size {hidden} could not be built "
                               "(see log)")
        return True
    return available(hidden)
