"""Progress bars that are live in a terminal and a few short lines a minute in a log file.

tqdm (and Lightning's bar, built on it) redraws with carriage returns: in a terminal that is one
live line, in a file it is one "line" of every redraw (a `make run` log was 1.16 MB, lines up to
53,000 characters). Every bar in kinegen comes from here: when the stream is not a terminal, a bar
prints a plain line at most every `LOG_INTERVAL_S` seconds, and its last state when it ends.
Lightning's bar on the same terms: kinegen.nn.lightning_bar (kept apart: this module is imported
by data preparation, which must not load Lightning).
"""

from __future__ import annotations

import re
import sys
import time
from typing import Any, Iterable, TextIO

from tqdm import tqdm

LOG_INTERVAL_S = 30.0  # a log line per bar at most this often, when the output is not a terminal
LOG_WIDTH = 160  # characters of a bar's line in a log (its numbers and the metrics after them)
_CONTROL = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def interactive(stream: TextIO | None = None) -> bool:
    """Whether `stream` (default stderr) is a terminal, where a live bar belongs."""
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class LogLines:
    """A file-like stream for tqdm that turns each redraw into one plain line (no carriage returns,
    no cursor moves, no blank clears, no repeat of the line before). With `every`, at most one line
    in that many seconds, the first after that long (a bar done sooner writes only its end); the
    latest held back is written by `write_pending` (at the bar's end)."""

    def __init__(self, stream: TextIO, every: float | None = None) -> None:
        self.stream, self.every = stream, every
        self.last, self.pending = "", ""
        self.shown = -float("inf") if every is None else time.monotonic()

    def write(self, text: str) -> int:
        for part in re.split(r"[\r\n]", _CONTROL.sub("", text)):
            line = part.strip()
            if not line or line == self.last:
                continue
            now = time.monotonic()
            if self.every is not None and now - self.shown < self.every:
                self.pending = line
                continue
            self._emit(line, now)
        return len(text)

    def write_pending(self) -> None:
        if self.pending and self.pending != self.last:
            self._emit(self.pending, time.monotonic())
        self.stream.flush()

    def _emit(self, line: str, now: float) -> None:
        self.stream.write(line + "\n")
        self.last, self.pending, self.shown = line, "", now

    def flush(self) -> None:
        self.stream.flush()


def bar(iterable: Iterable | None = None, *, file: TextIO | None = None, **kwargs: Any) -> tqdm:
    """tqdm as kinegen uses it: live in a terminal, throttled plain lines in a log."""
    stream = sys.stderr if file is None else file
    if interactive(stream):
        return tqdm(iterable, file=stream, **kwargs)
    # in a log: nothing for a bar done within the interval, then a line per interval, and its end
    # kept (leave) so that the log says how long the work took
    kwargs.update(mininterval=LOG_INTERVAL_S, maxinterval=10 * LOG_INTERVAL_S, delay=LOG_INTERVAL_S, leave=True)
    kwargs.setdefault("bar_format", "{l_bar}{bar:20}{r_bar}")
    return tqdm(iterable, file=LogLines(stream), dynamic_ncols=False, ncols=LOG_WIDTH, **kwargs)
