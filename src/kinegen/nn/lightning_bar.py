"""Lightning's progress bar on kinegen's terms (kinegen.progress): live in a terminal, a plain
line at most every `LOG_INTERVAL_S` seconds in a log."""

from __future__ import annotations

import sys
import time

from lightning.pytorch.callbacks import TQDMProgressBar
from lightning.pytorch.callbacks.progress.tqdm_progress import Tqdm

from kinegen import progress


class LightningBar(TQDMProgressBar):
    """Lightning's bar on the same terms: it updates every step in a terminal; in a log a line at
    most every `LOG_INTERVAL_S` seconds (epochs of a few steps included) and the last one at the end
    of training. Only the training bar is replaced: kinegen's Lightning fits have no validation,
    test or predict loops."""

    def __init__(self, description: str | None = None) -> None:
        super().__init__()
        self.description = description
        self._live = progress.interactive(sys.stdout)
        self._lines = None if self._live else progress.LogLines(sys.stdout, every=progress.LOG_INTERVAL_S)
        self._formatted = -float("inf")

    def _should_update(self, current: int, total: int) -> bool:
        if self._live:
            return super()._should_update(current, total)
        now = time.monotonic()  # formatting the bar every step costs time too: about once a second
        if self.is_enabled and (current == total or now - self._formatted >= 1.0):
            self._formatted = now
            return True
        return False

    def init_train_tqdm(self) -> Tqdm:
        if self._live:
            return super().init_train_tqdm()
        return Tqdm(desc=self.train_description, position=2 * self.process_position, disable=self.is_disabled,
                    leave=True, ncols=progress.LOG_WIDTH, file=self._lines, smoothing=0, bar_format=self.BAR_FORMAT)

    def on_train_end(self, trainer, pl_module) -> None:
        super().on_train_end(trainer, pl_module)
        if self._lines is not None:
            self._lines.write_pending()

    def on_train_epoch_start(self, trainer, *args) -> None:
        super().on_train_epoch_start(trainer, *args)
        if self.description:  # what is being trained, instead of 'Epoch 0'
            self.train_progress_bar.set_description(self.description)
