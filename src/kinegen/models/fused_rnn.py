"""Fused GRU/LSTM layers for the CPU: the same mathematics as nn.GRU/nn.LSTM, far fewer ops.

Why: on a CPU, autograd runs a small recurrent net as thousands of tiny operations and the time
goes to per-operation overhead. Here each layer is one autograd Function: the input projection
is one matmul over all steps, the recurrence (forward and backward) runs in a small C kernel
(kernels/recurrent.c, compiled with the system C compiler at first use and cached), and the
weight gradients are one matmul after the loop. Parameters are those of the stock module, so
the two paths are interchangeable; on CUDA the stock (cuDNN) path is always used.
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
SOURCE = Path(__file__).with_name("kernels") / "recurrent.c"
COMPILE = ["-O3", "-march=native", "-ffast-math", "-fPIC"]


def _cache_dir() -> Path:
    return Path(os.environ.get("KINEGEN_CACHE", Path.home() / ".cache" / "kinegen"))


def _cpu_signature() -> str:
    try:
        flags = next(l for l in Path("/proc/cpuinfo").read_text().splitlines() if l.startswith("flags"))
    except (OSError, StopIteration):
        flags = ""
    return platform.machine() + platform.processor() + flags


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL | None:
    """The compiled kernels, built once per source/CPU; None (stock path) if no compiler works."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        log.warning("no C compiler found: fused RNN kernels unavailable, using stock PyTorch RNNs")
        return None
    key = hashlib.sha256(SOURCE.read_bytes() + " ".join(COMPILE).encode() + _cpu_signature().encode()).hexdigest()[:16]
    target = _cache_dir() / f"recurrent-{key}.so"
    if not target.is_file():
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
            obj, lib = Path(tmp) / "recurrent.o", Path(tmp) / "recurrent.so"
            try:
                # -ffast-math only when compiling: linking with it would switch the whole process
                # to flush-to-zero (crtfastmath).
                subprocess.run([cc, *COMPILE, "-c", str(SOURCE), "-o", str(obj)], check=True, capture_output=True)
                subprocess.run([cc, "-shared", str(obj), "-o", str(lib), "-lm"], check=True, capture_output=True)
            except (OSError, subprocess.CalledProcessError) as exc:
                err = getattr(exc, "stderr", b"") or b""
                log.warning("building fused RNN kernels failed (%s): using stock RNNs", err.decode()[:300] or exc)
                return None
            os.replace(lib, target)
    return ctypes.CDLL(str(target))


def available() -> bool:
    return library() is not None


def _ptr(t: torch.Tensor) -> ctypes.c_void_p:
    return ctypes.c_void_p(t.data_ptr())


def _kernel(name: str, dtype: torch.dtype):
    suffix = {torch.float32: "f32", torch.float64: "f64"}.get(dtype)
    if suffix is None:
        raise TypeError(f"fused RNN supports float32 and float64, not {dtype}")
    return getattr(library(), f"{name}_{suffix}")


def _hidden_weight_grad(dgates: torch.Tensor, out: torch.Tensor, h0: torch.Tensor) -> torch.Tensor:
    """sum_t dgates[t]^T h[t-1], as one matmul over steps 1.. plus the h0 term (skipped when zero)."""
    T, B, G = dgates.shape
    H = out.shape[2]
    grad = dgates[1:].reshape((T - 1) * B, G).t() @ out[:-1].reshape((T - 1) * B, H)
    if h0.any():
        grad = grad + dgates[0].t() @ h0
    return grad


class GRULayer(torch.autograd.Function):
    """One GRU layer over a time-major (T, B, I) input from h0; returns all outputs (T, B, H)."""

    @staticmethod
    def forward(ctx, x, h0, w_ih, w_hh, b_ih, b_hh):
        T, B, _ = x.shape
        H = w_hh.shape[1]
        x, h0, w_hh, b_hh = x.contiguous(), h0.contiguous(), w_hh.contiguous(), b_hh.contiguous()
        gi = torch.addmm(b_ih, x.view(T * B, -1), w_ih.t()).view(T, B, 3 * H)
        out = x.new_empty(T, B, H)
        gates, ghn = x.new_empty(T, B, 3 * H), x.new_empty(T, B, H)
        w_t = w_hh.t().contiguous()
        _kernel("gru_forward", x.dtype)(T, B, H, _ptr(gi), _ptr(w_t), _ptr(b_hh), _ptr(h0),
                                        _ptr(out), _ptr(gates), _ptr(ghn))
        ctx.save_for_backward(x, h0, w_ih, w_hh, out, gates, ghn)
        return out

    @staticmethod
    def backward(ctx, dout):
        x, h0, w_ih, w_hh, out, gates, ghn = ctx.saved_tensors
        T, B, I = x.shape
        H = w_hh.shape[1]
        dout = dout.contiguous()
        dgi, dgh, dh0 = x.new_empty(T, B, 3 * H), x.new_empty(T, B, 3 * H), x.new_empty(B, H)
        _kernel("gru_backward", x.dtype)(T, B, H, _ptr(dout), _ptr(gates), _ptr(ghn), _ptr(out), _ptr(h0),
                                         _ptr(w_hh), _ptr(dgi), _ptr(dgh), _ptr(dh0))
        dgi2 = dgi.view(T * B, 3 * H)
        dx = (dgi2 @ w_ih).view(T, B, I) if ctx.needs_input_grad[0] else None
        return (dx, dh0, dgi2.t() @ x.view(T * B, I), _hidden_weight_grad(dgh, out, h0),
                dgi2.sum(0), dgh.view(T * B, 3 * H).sum(0))


class LSTMLayer(torch.autograd.Function):
    """One LSTM layer over a time-major (T, B, I) input from (h0, c0); returns outputs and cells."""

    @staticmethod
    def forward(ctx, x, h0, c0, w_ih, w_hh, b_ih, b_hh):
        T, B, _ = x.shape
        H = w_hh.shape[1]
        x, h0, c0, w_hh, b_hh = x.contiguous(), h0.contiguous(), c0.contiguous(), w_hh.contiguous(), b_hh.contiguous()
        gi = torch.addmm(b_ih, x.view(T * B, -1), w_ih.t()).view(T, B, 4 * H)
        out, cell, gates = x.new_empty(T, B, H), x.new_empty(T, B, H), x.new_empty(T, B, 4 * H)
        w_t = w_hh.t().contiguous()
        _kernel("lstm_forward", x.dtype)(T, B, H, _ptr(gi), _ptr(w_t), _ptr(b_hh), _ptr(h0), _ptr(c0),
                                         _ptr(out), _ptr(cell), _ptr(gates))
        ctx.save_for_backward(x, h0, c0, w_ih, w_hh, out, cell, gates)
        return out, cell

    @staticmethod
    def backward(ctx, dout, dcell):
        x, h0, c0, w_ih, w_hh, out, cell, gates = ctx.saved_tensors
        if dcell is not None and bool(dcell.abs().sum() > 0):
            raise RuntimeError("gradients through LSTM cell states are not supported by the fused path")
        T, B, I = x.shape
        H = w_hh.shape[1]
        dout = dout.contiguous()
        dpre, dh0, dc0 = x.new_empty(T, B, 4 * H), x.new_empty(B, H), x.new_empty(B, H)
        _kernel("lstm_backward", x.dtype)(T, B, H, _ptr(dout), _ptr(gates), _ptr(cell), _ptr(c0), _ptr(w_hh),
                                          _ptr(dpre), _ptr(dh0), _ptr(dc0))
        d2 = dpre.view(T * B, 4 * H)
        dx = (d2 @ w_ih).view(T, B, I) if ctx.needs_input_grad[0] else None
        bias = d2.sum(0)
        return dx, dh0, dc0, d2.t() @ x.view(T * B, I), _hidden_weight_grad(dpre, out, h0), bias, bias


def _layer_params(module: nn.RNNBase, layer: int, suffix: str = ""):
    return [getattr(module, f"{name}_l{layer}{suffix}") for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh")]


def fused_forward(module: nn.RNNBase, x: torch.Tensor) -> torch.Tensor:
    """Outputs of a unidirectional, biased, batch-first stock GRU/LSTM `module` on x, via the kernels."""
    if module.bidirectional or not module.bias or not module.batch_first or module.dropout:
        raise ValueError("fused path supports unidirectional, biased, batch-first RNNs without dropout")
    seq = x.transpose(0, 1)
    B, H = x.shape[0], module.hidden_size
    zeros = x.new_zeros(B, H)
    for layer in range(module.num_layers):
        params = _layer_params(module, layer)
        if isinstance(module, nn.GRU):
            seq = GRULayer.apply(seq, zeros, *params)
        else:
            seq, _ = LSTMLayer.apply(seq, zeros, zeros, *params)
    return seq.transpose(0, 1)


def use_fused(impl: str, x: torch.Tensor) -> bool:
    """`impl`: stock | fused | auto (fused on CPU when the kernels build, stock/cuDNN on GPU)."""
    if impl == "stock" or x.device.type != "cpu":
        return False
    if impl == "fused":
        if not available():
            raise RuntimeError("model.rnn_impl=fused but the fused kernels could not be built (see log)")
        return True
    return available()
