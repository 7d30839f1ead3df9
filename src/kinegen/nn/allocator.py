"""Keep freed memory in the process heap (glibc), so that big per-step buffers are not re-faulted.

Why: a bank of 60 BiLSTM classifiers allocates a few hundred MB of gates and states per step.
glibc serves such blocks with mmap and returns them to the OS on free, so every step touches
fresh pages and pays one page fault per 4 KB: measured ~40 % of a fused bank step on the 2-core
VM (504 -> 324 ms per step for 60 models). Serving all blocks from the heap and never trimming
it removes that; the price is that the process keeps its peak memory until it exits.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging

log = logging.getLogger(__name__)
M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_MAX = -1, -2, -4
_done = False


def retain_freed_memory() -> bool:
    """Ask glibc for heap-only allocation without trimming; False (and no change) elsewhere."""
    global _done
    if _done:
        return True
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        log.debug("no glibc mallopt: freed memory is returned to the OS as usual")
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    _done = bool(mallopt(M_MMAP_MAX, 0) and mallopt(M_TRIM_THRESHOLD, 2**31 - 1) and mallopt(M_TOP_PAD, 1 << 28))
    return _done
