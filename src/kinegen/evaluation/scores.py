"""D. TimeGAN's post-hoc scores per class, repeated, as two banks of small GRUs.

The reference versions break on 1-D data (a classifier of dim/2 = 0 units, a predictor that
predicts the last feature from no inputs). The 1-D variants used here:
- discriminative: a unidirectional GRU of `units` units with a linear read-out of its last valid
  state, trained on 80 % of the real (label 1) and synthetic (label 0) profiles of a class;
  score = |accuracy - 0.5| on the other 20 % (lower is better);
- predictive: a unidirectional GRU of `units` units with a per-step linear + sigmoid read-out,
  trained on synthetic profiles to predict x[t+1] from x[<=t] with an L1 loss (as the
  reference); score = mean absolute error on the real profiles, averaged per sequence as the
  reference does (lower is better). In one dimension it only asks whether the next speed follows
  from the past ones, which a smooth bell passes whatever its duration: degenerate, kept for
  comparison with the literature and left out of the headline tables.
The caller passes the held-out real profiles as `real`; the larger source of each class is
subsampled to the smaller one so a discriminator that learnt nothing scores 0.
Profiles are min-max scaled by the class's real peak, as the reference scales its data. Training
lengths follow the reference: 2000 (discriminator) and 5000 (predictor) iterations of batch 128.
"""

from __future__ import annotations

import lightning as L
import numpy as np
import torch

from kinegen.data.preprocessing import pad_to_longest
from kinegen.evaluation.bank import LinearBank, RecurrentBank
from kinegen.evaluation.discrimination import mean_std
from kinegen.evaluation.classifier import BankBatches, BankClassifier, fit_bank


class BankPredictor(L.LightningModule):
    """K one-step-ahead predictors (GRU + per-step sigmoid read-out)."""

    def __init__(self, models: int, units: int = 8, lr: float = 1e-3, impl: str = "auto") -> None:
        super().__init__()
        self.save_hyperparameters()
        self.encoder = RecurrentBank(models, 1, units, "gru", bidirectional=False, impl=impl)
        self.head = LinearBank(models, units, 1)

    def step_errors(self, x: torch.Tensor, lengths: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """|x^[t+1] - x[t+1]| per step and the mask of steps that have a next value."""
        inputs, target = x[..., :-1], x[..., 1:]
        pred = torch.sigmoid(self.head(self.encoder.all_states(inputs, (lengths - 1).clamp_min(1)))).squeeze(-1)
        mask = (torch.arange(target.shape[-1])[None, None, :] < (lengths - 1)[..., None]).float()
        return (pred - target).abs() * mask, mask

    def training_step(self, batch: dict, batch_idx: int) -> torch.Tensor:
        err, mask = self.step_errors(batch["x"], batch["lengths"])
        per_model = err.sum(dim=(1, 2)) / mask.sum(dim=(1, 2)).clamp_min(1)
        self.log("train/mae", per_model.mean(), prog_bar=True)
        return per_model.sum()

    def configure_optimizers(self):
        return torch.optim.Adam(self.parameters(), lr=self.hparams.lr, fused=True)


def timegan_scores(real: dict[str, list[np.ndarray]], synthetic: dict[str, list[np.ndarray]], cfg,
                   seed: int = 0, progress: bool = True) -> dict:
    """Discriminative and predictive scores per class, mean +- std over cfg.repeats."""
    names = list(real)
    profiles, owner, is_real = [], [], []
    rng = np.random.default_rng(seed)
    for c, name in enumerate(names):
        peak = max(p.max() for p in real[name])
        n = min(len(real[name]), len(synthetic[name]))
        pair = [[source[i] for i in sorted(rng.choice(len(source), n, replace=False))]
                for source in (real[name], synthetic[name])]
        for source, flag in zip(pair, (1, 0)):
            profiles += [p / peak for p in source]
            owner += [c] * len(source)
            is_real += [flag] * len(source)
    x, lengths = pad_to_longest(profiles)
    x, owner, is_real = x.astype(np.float32), np.array(owner), np.array(is_real)
    models = [(c, r) for c in range(len(names)) for r in range(cfg.repeats)]
    train, test, labels = [], [], np.full((len(models), len(x)), -1)
    for k, (c, _) in enumerate(models):
        idx = rng.permutation(np.flatnonzero(owner == c))
        # split real and synthetic separately so both are held out in the same proportion
        held = np.concatenate([i[: max(1, int(round(cfg.test_fraction * len(i))))] for i in
                               (idx[is_real[idx] == 1], idx[is_real[idx] == 0])])
        train.append(np.setdiff1d(idx, held))
        test.append(held)
        labels[k, idx] = is_real[idx]
    torch.manual_seed(seed)  # each bank its own initial weights: a generator's scores do not depend on what ran before
    disc = BankClassifier(len(models), 2, cfg.units, None, cfg.lr, cfg.impl, cell="gru", bidirectional=False)
    fit_bank(disc, BankBatches(x, lengths, labels, train, cfg.batch_size, 0, seed, steps=cfg.discriminator_steps),
             f"{len(models)} post-hoc discriminators ({len(names)} classes x {cfg.repeats} repeats)", progress)
    torch.manual_seed(seed + 1)
    pred_models = BankPredictor(len(models), cfg.units, cfg.lr, cfg.impl)
    synth_train = [np.flatnonzero((owner == c) & (is_real == 0)) for c, _ in models]
    fit_bank(pred_models, BankBatches(x, lengths, np.zeros((len(models), len(x)), dtype=np.int64), synth_train,
                                      cfg.batch_size, 0, seed + 1, steps=cfg.predictor_steps),
             f"{len(models)} post-hoc predictors ({len(names)} classes x {cfg.repeats} repeats)", progress)
    disc_scores, pred_scores = {n: [] for n in names}, {n: [] for n in names}
    with torch.no_grad():
        disc.eval()
        pred_models.eval()
        for k, (c, _) in enumerate(models):
            probs = disc.predict_pool(x[test[k]], lengths[test[k]])[k]
            acc = np.mean(probs.argmax(-1) == labels[k, test[k]])
            disc_scores[names[c]].append(abs(acc - 0.5))
            real_idx = np.flatnonzero((owner == c) & (is_real == 1))
            xs = torch.as_tensor(x[real_idx][:, : lengths[real_idx].max()])
            ls = torch.as_tensor(lengths[real_idx])
            err, mask = pred_models.step_errors(xs.expand(len(models), *xs.shape), ls.expand(len(models), *ls.shape))
            per_sequence = err[k].sum(-1) / mask[k].sum(-1).clamp_min(1)
            pred_scores[names[c]].append(float(per_sequence.mean()))
    return {"discriminative": {n: mean_std(v) for n, v in disc_scores.items()},
            "predictive": {n: mean_std(v) for n, v in pred_scores.items()},
            "repeats": int(cfg.repeats), "units": int(cfg.units)}
