"""Progress bars in a log: a few plain lines, not a redraw per step (a `make run` log was 1.16 MB)."""

import io
import time

import lightning as L
import pytest
import torch
from torch.utils.data import DataLoader, TensorDataset

from kinegen import progress
from kinegen.nn.lightning_bar import LightningBar
from tests.conftest import run_cli, write_manifest_dataset


def test_log_lines_drop_redraw_controls_blank_clears_and_repeats():
    buf = io.StringIO()
    lines = progress.LogLines(buf)
    lines.write("\rwork: 1/3\x1b[A")
    lines.write("\rwork: 1/3")
    lines.write("\r          \r")
    lines.write("\rwork: 3/3\n")
    assert buf.getvalue() == "work: 1/3\nwork: 3/3\n"


def test_log_lines_hold_back_lines_within_the_interval_and_write_the_last_at_the_end():
    buf = io.StringIO()
    lines = progress.LogLines(buf, every=3600)
    for k in range(100):
        lines.write(f"\rstep {k}")
    assert buf.getvalue() == ""  # within the first interval: nothing yet
    lines.write_pending()
    assert buf.getvalue() == "step 99\n"


def test_a_bar_in_a_file_writes_a_line_per_interval_and_its_end(monkeypatch):
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.05)
    buf = io.StringIO()
    started = time.monotonic()
    for _ in progress.bar(range(20_000), file=buf, desc="work", leave=False):
        time.sleep(0.00002)
    elapsed = time.monotonic() - started
    text = buf.getvalue()
    lines = text.splitlines()
    assert "\r" not in text and all(len(line) < 200 for line in lines)
    assert 2 <= len(lines) <= elapsed / 0.05 + 3  # throttled, not one per step
    assert "20000/20000" in lines[-1]  # the end is kept, even for a bar that a terminal clears


def test_a_bar_done_within_the_interval_writes_nothing_to_a_log():
    buf = io.StringIO()
    for _ in progress.bar(range(100), file=buf, desc="quick"):
        pass
    assert buf.getvalue() == ""


class _Tiny(L.LightningModule):
    def __init__(self):
        super().__init__()
        self.net = torch.nn.Linear(2, 1)

    def training_step(self, batch, batch_idx):
        (x,) = batch
        loss = self.net(x).pow(2).mean()
        self.log("loss", loss, prog_bar=True)
        return loss

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.01)


def test_lightning_bar_in_a_log_is_throttled_over_many_short_epochs(monkeypatch, capsys):
    # the shape models train for a number of steps over epochs of a few batches: a line per epoch
    # would be hundreds of lines per fit
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 3600)
    loader = DataLoader(TensorDataset(torch.randn(8, 2)), batch_size=2)
    trainer = L.Trainer(max_epochs=200, accelerator="cpu", logger=False, enable_checkpointing=False,
                        enable_model_summary=False, callbacks=[LightningBar("tiny fit")])
    trainer.fit(_Tiny(), loader)
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.strip()]
    assert "\r" not in out
    assert len(lines) == 1, lines  # a fit done within the interval: its end only
    assert lines[-1].startswith("tiny fit") and "4/4" in lines[-1]


@pytest.mark.slow  # a subprocess: make test-slow (CI runs it)
def test_a_training_run_logged_to_a_file_has_no_redraws(tmp_path):
    manifest = write_manifest_dataset(tmp_path / "rec")
    res = run_cli("profile=smoke", "data=manifest", "data.min_trials=2", "trainer.accelerator=cpu",
                  "evaluation.holdout=none", f"data.manifest={manifest}", "trainer.enable_progress_bar=true",
                  "class=W1-C", "logger=none", root=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    out = res.stdout + res.stderr
    assert "\r" not in out and max(len(line) for line in out.splitlines()) < 300
    assert "8/8" in out  # the training bar's end is there
