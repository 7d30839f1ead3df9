"""Functional PCA per class: the textbook model for small sets of smooth curves, a baseline to beat.

Each real profile is put on a normalised phase grid and divided by its peak (kinegen.generators.
fpca.basis); a PCA of those shapes keeps the fewest components that explain `variance` of their
variance (at most `max_components`; the default keeps them all). The `local` density moves only the
coarse components and keeps a sample's fine detail its source trial's own, so a sample cannot carry
roughness the people do not have. Each trial becomes [its scores, log duration, log peak], standardised, and a density over
those vectors (kinegen.generators.fpca.densities: `local`, a smoothed bootstrap with local
covariances within each person, or `mixture`, the first design's Gaussian mixture chosen by held-out
likelihood) is sampled as the training people's population, as one training person or as a new
person. A sample's shape is rebuilt through the components and rendered at its own length by a
cubic spline through the grid points, scaled to its peak. Where the inner split says so
(`detail_signs: auto`), its fine detail is made new: by default the capture's noise above
`noise_from_hz` drawn anew at the native rate (kinegen.generators.fpca.noise), the shape below it kept.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from kinegen.config_checks import require
from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.evaluation.two_sample import classifier_auc, native_features, shape_features
from kinegen.generators.base import Condition, FitContext, Generator, load_scheme, save_scheme
from kinegen.generators.fpca.basis import Basis, grid_size, render_many, shapes_of
from kinegen.generators.fpca.densities import DENSITIES, NEIGHBOURS_GRID, SOURCE_DRAWS, Density
from kinegen.generators.fpca.noise import NativeNoise
from kinegen.generators.persons import people_halves, person_halves, trial_persons
from kinegen.scheme import Scheme

NOVELTY_SPACES = ("vectors", "profiles", "coarse", "shape_features")  # where `smoothing: auto` measures how new its samples are
MIN_TRIALS = 8  # a class's trials fpca needs to choose its density (and half of them, to choose its detail)
INNER_SEEDS = (0, 1, 2)  # classifier seeds of `choose_signs`


def scales(z: np.ndarray, k: int) -> np.ndarray:
    """Each column's unit: one for all k shape scores (the root of their summed variance, so a
    distance between score vectors is the L2 distance between the shapes, and a component of tiny
    variance does not weigh as much as the first), their own for log duration and log peak (each of
    the three a block of unit variance)."""
    sd = z.std(0)
    return np.r_[np.full(k, np.sqrt(np.sum(sd[:k] ** 2))), sd[k:]] + 1e-9


DETAIL_JUDGED_ON = ("fitted", "fitted_and_unseen", "fitted_and_new_people")  # what `choose_signs` reads its options against (`detail_judged_on`)
NEW_DETAIL = ("windows", "rescaled", "matched", "cosine", "native")  # how detail drawn anew is made (`new_detail_by`)
AUTO_DETAIL = ("windows", "cosine")  # the ways `new_detail_by: auto` chooses among, the least changed first
DETAIL_RULES = ("nearest", "one_se")  # how `choose_signs` picks among its options' scores (`detail_rule`)
DRAWN_LABEL = {"cosine": "cosine signs", "windows": "sign windows", "rescaled": "flat signs rescaled",
               "matched": "flat signs matched", "native": "native-rate noise"}  # `choose_signs`' names where it chooses the way
AMPLITUDE_WAYS = ("rescaled", "matched")  # ways of new detail that draw an amplitude from the training trials'
GRID_DETAIL = ("cosine", "windows", *AMPLITUDE_WAYS)  # the ways `new_detail` makes on the phase grid (native: after rendering)
COARSE_CHOICES = (0.9, 0.99)  # `coarse: auto`: the shares of shape variance the density may move, the first design's first
MATCHED_NEIGHBOURS = 10  # `new_detail_by: matched`: the training trials nearest in (log duration, log peak) whose detail RMS a sample may take


def split_seed(seed: int, split: int) -> int:
    """The seed of inner split `split` of `choose_signs` (split 0: the fit's own, as the first design)."""
    return int(seed) if split == 0 else int(np.random.default_rng([int(seed), split]).integers(2**31 - 1))


def new_detail(detail: np.ndarray, rng: np.random.Generator, start: float = 0.0, by: str = "cosine",
               window: float = 1.0, amplitudes: np.ndarray | None = None) -> np.ndarray:
    """(n, grid) fine-detail curves made no trial's; `start`: the share of the grid's cosine
    coefficients, lowest first, whose part of the detail is kept as it is (the rest made new). `by`:
    - cosine: every coefficient's sign drawn anew: the same energy at each frequency (as rough as
      the source trial's), the pattern no trial's (a copied detail left samples nearer their sources
      than new trials at native rate: the surrogate, rounds 9-11). A cosine transform, not a Fourier
      one, so nothing wraps from one end of the movement to the other. A flipped coefficient spreads
      a kink over the whole movement: the detail keeps its spectrum but loses its kinks (round 16).
    - windows: the source's detail times a smooth random sign, sine windows of `window` times the
      grid at half overlap (their squares sum to one, so the energy is kept on average), each with
      its own sign and the lattice at a random offset: kinks stay where they were, whole stretches
      change sign (round 17). Where neighbouring signs differ the sum passes through 0, where they
      agree it reaches sqrt(2): each sample's detail is modulated between 0 and 1.41 over the
      movement, which widens the spread of its kinks (round 19).
    - rescaled: the same windows pushed to a flat sign (tanh(5 s) / tanh(5): stretches flipped,
      the magnitude kept) and the flipped detail scaled so that its RMS is one drawn from
      `amplitudes` (the training trials' own detail RMS): a flat sign alone leaves the native-rate
      features (which read |differences|) the source's, near-copies (round 19); the drawn
      amplitude varies between samples as it varies between trials, not within a movement.
    - matched: the same flat signs, each curve scaled to its own entry of `amplitudes` (one per
      curve: the caller draws it from the trials nearest the sample in duration and peak, since a
      class-wide amplitude was told apart, round 19)."""
    from scipy.fft import dct, idct

    if by not in GRID_DETAIL:
        raise KinegenError(f"fpca: new_detail makes {' | '.join(GRID_DETAIL)} on the grid, not {by!r}")
    kept = int(round(start * detail.shape[1]))
    if by == "cosine":
        coef = dct(detail, norm="ortho", axis=1)
        signs = rng.choice([-1.0, 1.0], coef.shape)
        signs[:, :kept] = 1.0
        return idct(coef * signs, norm="ortho", axis=1)
    envelope = sign_envelope(detail.shape, window, rng)
    if by in AMPLITUDE_WAYS:
        if amplitudes is None or len(amplitudes) == 0 or (by == "matched" and len(amplitudes) != len(detail)):
            raise KinegenError(f"fpca: new_detail_by {by} needs the training trials' detail amplitudes"
                               + (" (one per curve)" if by == "matched" else ""))
        flat = np.tanh(5.0 * envelope) / np.tanh(5.0)
        pool = np.asarray(amplitudes, float)
        drawn = pool if by == "matched" else rng.choice(pool, len(detail))
        envelope = flat * (drawn / (np.sqrt(np.mean((detail * flat) ** 2, axis=1)) + 1e-12))[:, None]
    if kept == 0:  # nothing kept as it is: no transform needed
        return detail * envelope
    low = dct(detail, norm="ortho", axis=1)
    low[:, kept:] = 0.0
    low = idct(low, norm="ortho", axis=1)
    return low + (detail - low) * envelope


def sign_envelope(shape: tuple[int, int], window: float, rng: np.random.Generator) -> np.ndarray:
    """(n, grid) smooth random signs: sum_j s_j w_j(t) with s_j = ±1 and sine windows w_j of width
    `window` times the grid centred every half width from a random offset, so sum_j w_j^2 = 1 and
    the mean square is 1 wherever the signs fall."""
    n, grid = shape
    hop = max(1.0, window * grid / 2)
    t = np.arange(grid)[None, :] + rng.uniform(0, hop, (n, 1))
    j = np.floor(t / hop).astype(int)
    phase = np.pi / 2 * (t / hop - j)
    s = rng.choice([-1.0, 1.0], (n, int(j.max()) + 2))
    return np.take_along_axis(s, j, 1) * np.cos(phase) + np.take_along_axis(s, j + 1, 1) * np.sin(phase)


class FPCA(Generator):
    scope = "class"
    conditions = "class"
    takes_person = True

    def __init__(self, grid: int | str = "auto", variance: float = 1.0, max_components: int = 512,
                 density: str = "local", coarse: float = 0.9, source_duration: bool = False,
                 neighbours: int | str = "auto",
                 smoothing: float | str = "auto", shrunk: bool = True, novelty: float = 1.0,
                 max_mixture: int = 8, holdout: float = 0.2, ridge: float = 1e-3, match_radius: bool = True,
                 neighbour_choices: Sequence[int] = NEIGHBOURS_GRID, novelty_space: str = "profiles",
                 detail_mix: float = 0.0, detail_signs: bool | str = "auto", signs_from: float = 0.0,
                 sources: str = "bootstrap", new_detail_by: str = "cosine", sign_window: float = 1.0,
                 detail_judged_on: str = "fitted", detail_splits: int = 1, detail_rule: str = "nearest",
                 noise_from_hz: float = 2.0, coarse_choices: Sequence[float] = COARSE_CHOICES,
                 drawn_novelty_space: str = "same") -> None:
        f = "generator.model."
        require(grid == "auto" or (isinstance(grid, int) and grid >= 8), f + "grid", grid,
                "auto (the longest training trial's samples) or an integer >= 8")
        require(0 < variance <= 1, f + "variance", variance, "a share in (0, 1]")
        require(isinstance(max_components, int) and max_components >= 1, f + "max_components", max_components,
                "an integer >= 1")
        require(density in DENSITIES, f + "density", density, " | ".join(DENSITIES))
        require(neighbours == "auto" or (isinstance(neighbours, int) and neighbours >= 1), f + "neighbours", neighbours,
                "auto (chosen on an inner split of the training trials) or an integer >= 1")
        require(smoothing == "auto" or (isinstance(smoothing, (int, float)) and smoothing >= 0), f + "smoothing",
                smoothing, "auto (chosen on an inner split of the training trials) or a number >= 0")
        require(isinstance(shrunk, bool), f + "shrunk", shrunk, "true | false")
        require(novelty > 0, f + "novelty", novelty, "a number > 0 (1: as new as new trials of the same people)")
        require(isinstance(max_mixture, int) and max_mixture >= 1, f + "max_mixture", max_mixture, "an integer >= 1")
        require(0 < holdout < 1, f + "holdout", holdout, "a share in (0, 1)")
        require(ridge > 0, f + "ridge", ridge, "a number > 0")
        require(coarse == "auto" or (isinstance(coarse, (int, float)) and 0 < coarse <= 1), f + "coarse", coarse,
                "a share in (0, 1] | auto (one of coarse_choices per class, on the inner split detail_signs auto reads)")
        require(coarse != "auto" or detail_signs == "auto", f + "coarse", coarse,
                "a share where detail_signs is fixed (auto compares the inner split's scores detail_signs auto computes)")
        require(bool(list(coarse_choices)) and all(isinstance(c, (int, float)) and 0 < c <= 1 for c in coarse_choices),
                f + "coarse_choices", coarse_choices, "a list of shares in (0, 1]")
        require(isinstance(source_duration, bool), f + "source_duration", source_duration, "true | false")
        require(isinstance(match_radius, bool), f + "match_radius", match_radius, "true | false")
        require(novelty_space in NOVELTY_SPACES, f + "novelty_space", novelty_space, " | ".join(NOVELTY_SPACES))
        require(drawn_novelty_space in ("same", *NOVELTY_SPACES), f + "drawn_novelty_space", drawn_novelty_space,
                "same (as novelty_space) | " + " | ".join(NOVELTY_SPACES) + " (where a class's detail is drawn anew)")
        require(isinstance(detail_mix, (int, float)) and 0 <= detail_mix <= 1, f + "detail_mix", detail_mix,
                "a share in [0, 1] (0: a sample's fine detail is its source trial's own)")
        require(isinstance(detail_signs, bool) or detail_signs == "auto", f + "detail_signs", detail_signs,
                "true | false | auto (chosen on an inner split of the training trials)")
        require(isinstance(signs_from, (int, float)) and 0 <= signs_from < 1, f + "signs_from", signs_from,
                "a share in [0, 1) of the cosine coefficients, lowest first, whose signs are kept")
        require(sources in SOURCE_DRAWS, f + "sources", sources, " | ".join(SOURCE_DRAWS))
        require(new_detail_by in (*NEW_DETAIL, "auto"), f + "new_detail_by", new_detail_by,
                " | ".join(NEW_DETAIL) + " | auto (chosen with the detail's source, detail_signs: auto)")
        require(new_detail_by != "auto" or detail_signs == "auto", f + "new_detail_by", new_detail_by,
                "cosine or windows where detail_signs is fixed (auto chooses on the inner split detail_signs: auto runs)")
        require(isinstance(sign_window, (int, float)) and sign_window > 0, f + "sign_window", sign_window,
                "a number > 0 (each window's width in grids)")
        require(detail_judged_on in DETAIL_JUDGED_ON, f + "detail_judged_on", detail_judged_on,
                " | ".join(DETAIL_JUDGED_ON))
        require(isinstance(detail_splits, int) and not isinstance(detail_splits, bool) and detail_splits >= 1,
                f + "detail_splits", detail_splits, "an integer >= 1 (inner splits whose scores are averaged)")
        require(detail_rule in DETAIL_RULES, f + "detail_rule", detail_rule, " | ".join(DETAIL_RULES))
        require(detail_rule != "one_se" or detail_splits >= 2, f + "detail_rule", detail_rule,
                "nearest where detail_splits is 1 (one_se needs the spread of at least 2 inner splits)")
        require(isinstance(noise_from_hz, (int, float)) and not isinstance(noise_from_hz, bool) and noise_from_hz > 0,
                f + "noise_from_hz", noise_from_hz, "a frequency > 0 (Hz; native: the band whose noise is drawn anew)")
        choices = list(neighbour_choices)
        require(bool(choices) and all(isinstance(k, int) and k >= 1 for k in choices), f + "neighbour_choices",
                neighbour_choices, "a list of integers >= 1")
        self.settings = dict(grid=grid, variance=variance, max_components=max_components, density=density,
                             coarse=coarse, source_duration=source_duration, neighbours=neighbours,
                             smoothing=smoothing, shrunk=shrunk, novelty=novelty, max_mixture=max_mixture,
                             holdout=holdout, ridge=ridge, match_radius=match_radius, neighbour_choices=choices,
                             novelty_space=novelty_space, detail_mix=float(detail_mix),
                             detail_signs=detail_signs, signs_from=float(signs_from), sources=sources,
                             new_detail_by=new_detail_by, sign_window=float(sign_window),
                             detail_judged_on=detail_judged_on, detail_splits=int(detail_splits),
                             detail_rule=detail_rule, noise_from_hz=float(noise_from_hz),
                             coarse_choices=[float(c) for c in coarse_choices],
                             drawn_novelty_space=drawn_novelty_space)
        self.fs = 0.0
        self.basis: Basis | None = None
        self.z_mean = self.z_std = np.zeros(0)
        self.density: Density | None = None
        self.fine: list[bool] = []  # the components that carry fine detail (not smoothed by `local`)
        self.amplitudes: list[float] = []  # each training trial's fine-detail RMS on the grid (`new_detail_by: rescaled`)
        self.amplitude_keys: list[list[float]] = []  # each training trial's (log duration, log peak) (`matched`)
        self.noise: NativeNoise | None = None  # the training residuals' native-rate noise (`new_detail_by: native`)
        self.signs = detail_signs is True  # the fine detail's signs drawn anew (`detail_signs`, resolved)
        self.signs_scores: dict = {}  # detail_signs auto: option -> its inner score (`choose_signs`)
        self.detail_by = "cosine" if new_detail_by == "auto" else new_detail_by  # `new_detail_by`, resolved
        self.coarse_scores: dict = {}  # coarse auto: share -> its inner score (`choose_coarse`)
        self.coarse_chosen: float | None = None  # coarse auto: the share kept
        self.novelty_in = novelty_space  # where the density's smoothing was chosen (`drawn_novelty_space`, resolved)

    def _new_density(self) -> Density:
        return DENSITIES[self.settings["density"]].from_settings(self.settings)

    def fit(self, real: ProfileSet, scheme: Scheme, seed: int = 0, context: FitContext | None = None) -> "FPCA":
        self._fitted_on(real, scheme)
        if len(real) < MIN_TRIALS:
            raise KinegenError(f"fpca: {len(real)} profiles are too few to choose its density on held-out trials "
                               f"(need {MIN_TRIALS})")
        if self.settings["coarse"] == "auto":
            return self.choose_coarse(real, scheme, seed)
        self.fs = float(real.fs)
        grid = grid_size(self.settings["grid"], real.lengths)
        shapes, peaks = shapes_of(real.profiles, grid)
        self.basis = Basis.fit(shapes, self.settings["variance"], self.settings["max_components"])
        durations = np.array([len(p) / real.fs for p in real.profiles])
        z = np.column_stack([self.basis.scores(shapes), np.log(durations), np.log(peaks)])
        self.z_mean, self.z_std = z.mean(0), scales(z, len(self.basis.components))
        persons = trial_persons(real)
        k = len(self.basis.components)
        share = np.cumsum(self.basis.variances) / max(np.sum(self.basis.variances), 1e-12)
        coarse = int(min(np.searchsorted(share, self.settings["coarse"]) + 1, k))
        # the peak is never detail; the duration is where the fine detail should keep the sample
        # spacing it was recorded at (rendered at another length, a trial's detail is stretched)
        detail = np.r_[np.arange(k) >= coarse, self.settings["source_duration"], False]
        self.fine = detail[:k].tolist()
        # what the ways of new detail read, fitted whatever `new_detail_by` is (cheap): a fit whose
        # detail is fixed is resampled under another way (`sampling_settings`, the ablation's rows)
        fine = detail[:k]
        if fine.any():
            self.amplitudes = np.sqrt(np.mean((z[:, :k][:, fine] @ self.basis.components[fine]) ** 2, axis=1)).tolist()
            self.amplitude_keys = z[:, k:k + 2].tolist()  # each trial's (log duration, log peak), for `matched`
            smooth = render_many(np.clip(self._coarse_part(z[:, :k]), 0, None), real.lengths, peaks)
            self.noise = NativeNoise.fit(real.profiles, smooth, self.fs, self.settings["noise_from_hz"])
        if self.settings["detail_signs"] == "auto":  # its inner split fits models of its own, not this density
            self.signs, self.detail_by, self.signs_scores = self.choose_signs(real, scheme, seed)
        # detail drawn anew: the smoothing chosen where the new detail cannot stand in for the coarse
        # part's distance from its source (`drawn_novelty_space`, round 22); the density fitted once
        drawn = self.settings["drawn_novelty_space"]
        self.novelty_in = drawn if self.signs and drawn != "same" else self.settings["novelty_space"]
        self.density = self._new_density().fit((z - self.z_mean) / self.z_std, persons, seed, detail,
                                               self._novelty_rows(self.novelty_in, real, detail))
        return self

    def _novelty_rows(self, space: str, real: ProfileSet, detail: np.ndarray):
        """Standardised vectors -> the rows among which the density measures its samples' novelty
        (`novelty_space`); None: the vectors themselves."""
        if space == "profiles":
            return self._standardised_profiles
        if space == "coarse":
            return lambda v: list(v[:, ~detail])
        return self._shape_rows(real) if space == "shape_features" else None

    def choose_coarse(self, real: ProfileSet, scheme: Scheme, seed: int) -> "FPCA":
        """`coarse: auto`: a model fitted per share in `coarse_choices` (each choosing its own detail),
        and the one whose best detail option the inner split reads nearest 0.5 kept (the first on a
        tie, or where the class is too small to score). Why: moving 1-2 components left the
        surrogate's shapes near-copies of the trials fitted in 1 of 3 seeds, and moving more (0.99)
        cured that there but not on reach_size (round 20); the inner split of the training trials,
        the same one `detail_signs: auto` reads, judges it per class."""
        fitted = {c: FPCA(**{**self.settings, "coarse": c}).fit(real, scheme, seed) for c in self.settings["coarse_choices"]}
        scores = {c: min(m.signs_scores.values()) for c, m in fitted.items() if m.signs_scores}
        best = min(scores, key=scores.get) if len(scores) == len(fitted) else next(iter(fitted))  # min: the first on a tie
        settings = self.settings
        self.__dict__.update(fitted[best].__dict__)
        self.settings, self.coarse_scores = settings, {str(c): round(float(v), 4) for c, v in scores.items()}
        self.coarse_chosen = float(best)
        return self

    def choose_signs(self, real: ProfileSet, scheme: Scheme, seed: int) -> tuple[bool, str, dict]:
        """`detail_signs: auto`: whether a sample's fine detail is its source's own or drawn anew, on
        an inner split of the training trials (`person_halves`; held-out people never read). A model
        of the same settings is fitted on half of every person's trials and samples as many profiles
        as that half has, both ways; each is scored by how far the battery's trial-level tests (shape
        and native-rate gradient boosting, random folds, the samples against the very trials fitted)
        read from 0.5, |AUC - 0.5| averaged over both tests and INNER_SEEDS classifier seeds: a copied
        detail reads below 0.5 (near-copies: the surrogate, whose detail is marker noise), a detail
        no person has reads above it (the real sets, whose detail belongs to the movement). The
        nearer to 0.5 wins; own detail on a tie, and where half of the trials are too few to fit
        (under MIN_TRIALS). `new_detail_by: auto`: both ways of drawing anew are candidates (round
        17: sign windows kept W2-NC's kinks, cosine signs suited the careful classes).
        `detail_judged_on: fitted_and_unseen` reads every option also against the other half of each
        person's trials (trials the inner model never saw, as the battery's new people are never
        seen): against the fitted half a detail that loses the kinks and a coarse part near its
        source pull the AUC opposite ways and can cancel (W2-NC's cosine signs read 0.55 there and
        0.61 against new people, round 18); against unseen trials no copy reads low.
        `fitted_and_new_people` splits by people instead (`people_halves`: half of the people
        fitted, the other half new; trial halves where the class has fewer than four people) and
        reads every option also against the new people, each AUC taken from the one the fitted
        people's own trials read against them (the floor there is not 0.5: people differ), as the
        battery's new-people way reads a generator beside its floor.
        `detail_splits`: the scores are averaged over that many inner splits (each its own halves,
        inner fit and draws; one split's scores spread by 0.02-0.04 on the surrogate, as much as
        its options differ, round 19). `detail_rule: one_se` takes the least changed option (own,
        then sign windows, then cosine signs) whose mean score is within one standard error of the
        best one's (the SE of their paired difference over the splits; the one-standard-error rule
        of CART, Breiman et al. 1984): a difference the splits cannot resolve keeps more of the
        source's detail; `nearest` takes the lowest mean (the first design)."""
        splits = self.settings["detail_splits"]
        by = self.settings["new_detail_by"]
        options = {"own": (False, self.detail_by)}
        options.update({DRAWN_LABEL[b]: (True, b) for b in AUTO_DETAIL} if by == "auto" else {"drawn anew": (True, by)})
        per_split = []
        for r in range(splits):
            scored = self._inner_scores(real, scheme, split_seed(seed, r), r, options)
            if scored is None:  # half of the trials too few to fit (as on every split: the halves' sizes are alike)
                return False, self.detail_by, {}
            per_split.append(scored)
        table = np.array([[s[name] for name in options] for s in per_split])  # (splits, options)
        scores = {name: round(float(v), 4) for name, v in zip(options, table.mean(0))}
        if self.settings["detail_rule"] == "one_se":
            best = int(np.argmin(table.mean(0)))
            # the least changed option (own, sign windows, cosine signs) no worse than the best by
            # more than one standard error of their paired difference over the inner splits
            pick = next(i for i in range(len(options))
                        if (d := table[:, i] - table[:, best]).mean() <= d.std(ddof=1) / np.sqrt(len(d)))
            chosen = list(options)[pick]
        else:
            chosen = min(scores, key=lambda k: (scores[k], k != "own"))  # own on a tie
        return options[chosen][0], options[chosen][1], scores

    def _inner_scores(self, real: ProfileSet, scheme: Scheme, seed: int, split: int, options: dict) -> dict | None:
        """One inner split's score of every option (`choose_signs`): |AUC - target| averaged over the
        shape and native tests and INNER_SEEDS classifier seeds; None where the fitted half is too
        small. Split 0 draws as the first design's single split did."""
        judged = self.settings["detail_judged_on"]
        persons = trial_persons(real)
        people_rng = np.random.default_rng([seed, 1] if split == 0 else [seed, 1, split])
        by_people = people_halves(persons, people_rng) if judged == "fitted_and_new_people" else None
        fit = by_people if by_people is not None else person_halves(persons, np.random.default_rng(seed))
        if fit.sum() < MIN_TRIALS:
            return None
        half = real.select(fit)
        inner = FPCA(**{**self.settings, "detail_signs": False, "new_detail_by": self.detail_by}).fit(half, scheme, seed)
        condition = Condition.of_class(scheme, str(real.meta["class_name"][0]))
        features = (shape_features, native_features)  # the battery's shape (32-point grid) and native tests
        fitted = [f(half.profiles, real.fs) for f in features]
        against = [(fitted, np.full((len(features), len(INNER_SEEDS)), 0.5))]  # (rows per feature, target AUCs)
        if judged == "fitted_and_unseen" or (judged == "fitted_and_new_people" and by_people is not None):
            other = [f(real.select(~fit).profiles, real.fs) for f in features]
            target = (np.full((len(features), len(INNER_SEEDS)), 0.5) if by_people is None else
                      np.array([[classifier_auc(mine, rows, s) for s in INNER_SEEDS] for mine, rows in zip(fitted, other)]))
            against.append((other, target))
        scores = {}
        for name, (option, way) in options.items():
            drawn = inner.resampled({"detail_signs": option, "new_detail_by": way}).sample(
                len(half), condition, np.random.default_rng(seed))
            rows_of = [f(drawn, real.fs) for f in features]
            off = [abs(classifier_auc(mine, rows, s) - target[i, j]) for part, target in against
                   for i, (mine, rows) in enumerate(zip(rows_of, part)) for j, s in enumerate(INNER_SEEDS)]
            scores[name] = float(np.mean(off))
        return scores

    def _shape_rows(self, real: ProfileSet):
        """Standardised vectors -> the battery's shape features of their profiles (32 points over
        each one's own duration, then duration, peak, time to peak), each column in units of the
        training trials' spread: where the battery's shape test found fpca's samples nearer their
        sources than new trials (the surrogate, round 11)."""
        own = shape_features(real.profiles, real.fs)
        centre, unit = own.mean(0), own.std(0) + 1e-9
        return lambda v: list((shape_features(self._standardised_profiles(v), self.fs) - centre) / unit)

    @property
    def chosen(self) -> str:
        """What the fit chose (the density's line, and the fine detail's source where `auto` chose it):
        for summaries and tests."""
        line = self.density.chosen() if self.density else ""
        if self.coarse_scores:
            line = f"coarse {self.coarse_chosen:g} (" + ", ".join(f"{k} {v:.3f}" for k, v in self.coarse_scores.items()) + "); " + line
        if self.signs_scores:
            listed = ", ".join(f"{k} {v:.3f}" for k, v in self.signs_scores.items())
            how = ("drawn anew" if self.settings["new_detail_by"] != "auto" else f"by {DRAWN_LABEL[self.detail_by]}")
            line += f"; detail {how if self.signs else 'own'} ({listed})"
        if self.novelty_in != self.settings["novelty_space"]:
            line += f"; novelty among {self.novelty_in}"
        return line

    def sampling_settings(self) -> frozenset[str]:
        """`detail_signs`, where fixed, changes only how the fitted model renders its samples."""
        fixed = frozenset({"detail_signs", "signs_from", "new_detail_by", "sign_window"})
        return frozenset() if self.settings["detail_signs"] == "auto" else fixed

    def resampled(self, settings) -> "FPCA":
        other = self._with_settings(settings)
        other.signs = other.settings["detail_signs"] is True
        other.detail_by = self.detail_by if other.settings["new_detail_by"] == "auto" else other.settings["new_detail_by"]
        return other

    def sample(self, n: int, condition: Condition, rng: np.random.Generator) -> list[np.ndarray]:
        self.check_condition(condition)
        v = self.density.draw(int(n), condition.person, rng)
        return self._standardised_profiles(v, rng if self.signs else None)

    def _standardised_profiles(self, v: np.ndarray, signs: np.random.Generator | None = None) -> list[np.ndarray]:
        """The profiles of standardised vectors [scores, log duration, log peak]: shapes through the
        basis, each rendered at its own length and peak. `signs`: the fine detail made new (`new_detail`)."""
        z = v * self.z_std + self.z_mean
        k = len(self.basis.components)
        lengths = np.maximum(2, np.round(np.exp(z[:, k]) * self.fs).astype(int))
        scores, peaks = z[:, :k], np.exp(z[:, k + 1])
        if signs is not None and self.detail_by == "native":
            return self._renoised(scores, lengths, peaks, signs)
        if signs is None or not any(self.fine):
            shapes = self.basis.shapes(scores)
        else:
            fine = np.asarray(self.fine, bool)
            amplitudes = (self._matched_amplitudes(z[:, k:k + 2], signs) if self.detail_by == "matched"
                          else np.asarray(self.amplitudes))
            detail = new_detail(scores[:, fine] @ self.basis.components[fine], signs, self.settings["signs_from"],
                                self.detail_by, self.settings["sign_window"], amplitudes)
            shapes = np.clip(self._coarse_part(scores) + detail, 0, None)
        return render_many(shapes, lengths, peaks)

    def _coarse_part(self, scores: np.ndarray) -> np.ndarray:
        """(n, grid) the mean shape plus the coarse components of `scores` (not clipped): what the
        density moves, beneath any fine detail."""
        fine = np.asarray(self.fine, bool)
        return self.basis.mean + scores[:, ~fine] @ self.basis.components[~fine]

    def _renoised(self, scores: np.ndarray, lengths: np.ndarray, peaks: np.ndarray,
                  rng: np.random.Generator) -> list[np.ndarray]:
        """`new_detail_by: native`: each profile rendered with its source's own detail, then its band
        above `noise_from_hz` (against the render of its coarse part) drawn anew from the fitted noise."""
        if self.noise is None:
            raise KinegenError("fpca: new_detail_by native needs the noise model fitted on the training trials")
        profiles = render_many(self.basis.shapes(scores), lengths, peaks)
        smooth = render_many(np.clip(self._coarse_part(scores), 0, None), lengths, peaks)
        return [self.noise.redrawn(p, s, rng) for p, s in zip(profiles, smooth)]

    def _matched_amplitudes(self, keys: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Per sample, the detail RMS of one of the MATCHED_NEIGHBOURS training trials nearest it in
        (log duration, log peak), each in the training trials' SD (`new_detail_by: matched`)."""
        known, pool = np.asarray(self.amplitude_keys, float), np.asarray(self.amplitudes, float)
        unit = known.std(0) + 1e-9
        d = np.linalg.norm((keys[:, None, :] - known[None, :, :]) / unit, axis=2)
        m = min(MATCHED_NEIGHBOURS, len(pool))
        near = np.argpartition(d, m - 1, axis=1)[:, :m]
        return pool[near[np.arange(len(keys)), rng.integers(0, m, len(keys))]]

    def save(self, folder: Path) -> None:
        state = {"settings": self.settings, "fs": self.fs, "pca_mean": self.basis.mean.tolist(),
                 "components": self.basis.components.tolist(),
                 "variances": self.basis.variances.tolist(), "z_mean": self.z_mean.tolist(),
                 "z_std": self.z_std.tolist(), "chosen": self.chosen, "density": self.density.state(),
                 "fine": self.fine, "signs": self.signs, "signs_scores": self.signs_scores, "detail_by": self.detail_by,
                 "amplitudes": self.amplitudes, "amplitude_keys": self.amplitude_keys,
                 "noise": self.noise.state() if self.noise else None, "coarse_scores": self.coarse_scores,
                 "coarse_chosen": self.coarse_chosen, "novelty_in": self.novelty_in}
        (Path(folder) / "model.json").write_text(json.dumps({**state, **save_scheme(self)}))

    @classmethod
    def load(cls, folder: Path) -> "FPCA":
        stored = json.loads((Path(folder) / "model.json").read_text())
        gen = cls(**stored["settings"])
        load_scheme(gen, stored)
        gen.fs = float(stored["fs"])
        gen.basis = Basis(*(np.asarray(stored[k], float) for k in ("pca_mean", "components", "variances")))
        gen.z_mean, gen.z_std = np.asarray(stored["z_mean"], float), np.asarray(stored["z_std"], float)
        gen.density = DENSITIES[gen.settings["density"]].from_state(stored["density"])
        gen.fine = list(stored.get("fine", []))
        gen.amplitudes = list(stored.get("amplitudes", []))
        gen.amplitude_keys = list(stored.get("amplitude_keys", []))
        gen.noise = NativeNoise.from_state(stored["noise"]) if stored.get("noise") else None
        gen.coarse_scores = dict(stored.get("coarse_scores", {}))
        gen.coarse_chosen = None if stored.get("coarse_chosen") is None else float(stored["coarse_chosen"])
        gen.signs, gen.signs_scores = bool(stored.get("signs", False)), dict(stored.get("signs_scores", {}))
        gen.detail_by = str(stored.get("detail_by", "cosine"))
        gen.novelty_in = str(stored.get("novelty_in", gen.settings["novelty_space"]))
        return gen
