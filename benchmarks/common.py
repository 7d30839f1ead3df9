"""Shared timing helpers for the benchmarks: medians after warm-up, the machine's thread count."""

from __future__ import annotations

import statistics
import time
from typing import Callable, Hashable

import torch


def paired_ms(fns: dict[Hashable, Callable[[], object]], repeats: int = 20, warmup: int = 3,
              settle: int = 1) -> dict[Hashable, float]:
    """Median ms of each function, their repeats interleaved in rounds (a, b, a, b, ...).

    Why: this VM's speed drifts by tens of percent over minutes; timing the paths in turn makes
    their ratio see the same machine, where back-to-back blocks of repeats did not. Each timed
    call follows `settle` untimed ones of the same function, so that it finds its own data in
    the caches as when it runs alone (a small step timed right after a bank step was slower).
    """
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    times: dict[Hashable, list[float]] = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            for _ in range(settle):
                fn()
            t = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t)
    return {name: 1000 * statistics.median(ts) for name, ts in times.items()}


def median_ms(fn: Callable[[], object], repeats: int = 20, warmup: int = 3) -> float:
    return paired_ms({"": fn}, repeats, warmup, settle=0)[""]


def machine() -> str:
    return f"torch {torch.__version__}, {torch.get_num_threads()} threads"


def table(rows: list[tuple], header: tuple) -> str:
    cells = [tuple(str(c) for c in header)] + [tuple(f"{c:.2f}" if isinstance(c, float) else str(c) for c in r)
                                               for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = [" | ".join(c.ljust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "-+-".join("-" * w for w in widths))
    return "\n".join(lines)


REFERENCE_GFLOPS = 58.0  # single-core sgemm of the slowest machine of this kind: targets are met projected to it


def sgemm_gflops(n: int = 1024, repeats: int = 20) -> float:
    """Single-thread float32 matrix product speed, the figure machines are compared by."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        a, b = torch.randn(n, n), torch.randn(n, n)
        for _ in range(3):
            a @ b
        began = time.perf_counter()
        for _ in range(repeats):
            a @ b
        return 2 * n ** 3 * repeats / (time.perf_counter() - began) / 1e9
    finally:
        torch.set_num_threads(threads)
