"""Every path under `outputs/`, in one place, and the loaders of what stages leave there.

Stages ask a `Layout` where to write and where to read; none imports another stage for a path.
`outputs` is `paths.outputs`: `outputs/` for the study, `outputs/<data.outputs>` for each embedded
real dataset (outputs/handovers/, outputs/reach_size/), the same tree below each. The
cross-dataset board is apart, in `paths.benchmark` (outputs/benchmark/<data>/, report.html).

    outputs/data/<data>/processed.npz, holdout.json, summary.md, trials.csv   (data.processed)
    outputs/train/<profile>/<generator>/<class>/seed<k>/     one class's synthetic set, model, summary
    outputs/train/<profile>/<generator>/_model/seed<k>/      the one model of a joint generator
    outputs/replay/<profile>/<generator>/seed<k>/<class>/    robot replays
    outputs/legibility/<profile>/<generator>/seed<k>/        the legibility loop
    outputs/legibility_metrics/<profile>-<generator>-seed<k>.json
    outputs/evaluations/<profile>/<generator>/seed<k>.json   one evaluation's numbers (over-seeds tables)
    outputs/samples/<profile>/<generator>/seed<k>/<name>/    profiles asked for with stage=sample
    outputs/crossfit/<profile>/<generator>/seed<k>/          fold<k>.npz: fitted without people fold k (stage=crossfit)
    outputs/report/                                          the report; outputs/metrics.json, plots/ for DVC
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

from hydra.utils import get_class
from omegaconf import DictConfig

from kinegen.data.profiles import ProfileSet
from kinegen.errors import KinegenError
from kinegen.scheme import Scheme

log = logging.getLogger(__name__)

JOINT = "_model"  # folder of a joint generator's one model, beside the class folders


def load_model(folder: Path):
    """The fitted generator saved in one model folder: a joint model's (its fit.json names the
    class) or a class's (its summary.json does; a joint generator's class folder points to the
    joint model beside it). Asked by Layout's loaders and by kinegen.api."""
    folder = Path(folder)
    stamp = folder / "fit.json"
    if stamp.is_file():
        return get_class(json.loads(stamp.read_text())["target"]).load(folder)
    summary = json.loads((folder / "summary.json").read_text())
    if summary.get("scope") == "joint":
        return load_model(folder.parent.parent / JOINT / folder.name)
    if not summary.get("target"):
        raise KinegenError(f"{folder}: trained before the generator contract recorded its class; retrain "
                           f"(python run.py generator={folder.parent.parent.name} force=true)")
    return get_class(summary["target"]).load(folder)


@dataclass(frozen=True)
class Layout:
    outputs: Path
    profile: str
    seed: int

    @classmethod
    def of(cls, cfg: DictConfig, seed: int | None = None) -> "Layout":
        return cls(Path(cfg.paths.outputs), str(cfg.profile_name), int(cfg.seed if seed is None else seed))

    # ---- training
    def generators_dir(self) -> Path:
        return self.outputs / "train" / self.profile

    def train_dir(self, generator: str, class_name: str) -> Path:
        return self.generators_dir() / generator / class_name / f"seed{self.seed}"

    def joint_dir(self, generator: str) -> Path:
        return self.generators_dir() / generator / JOINT / f"seed{self.seed}"

    def checkpoint(self, generator: str, class_name: str) -> Path:
        return self.train_dir(generator, class_name).with_name(f".seed{self.seed}.ckpt")

    def synthetic(self, generator: str, class_name: str) -> Path:
        return self.train_dir(generator, class_name) / "synthetic.npz"

    def trained_generators(self, scheme: Scheme) -> list[str]:
        """Generators with a synthetic set of every class of the scheme for this profile and seed."""
        root = self.generators_dir()
        if not root.is_dir():
            return []
        return sorted(d.name for d in root.iterdir() if d.is_dir() and
                      all(self.synthetic(d.name, n).is_file() for n in scheme.classes))

    def load_synthetic(self, generator: str, scheme: Scheme, min_profiles: int = 0, expect: dict | None = None,
                       stale: str = "error") -> dict[str, ProfileSet]:
        """Every class's synthetic set of one generator; a missing or too small one is named with the fix.

        `expect` (`Parts.provenance()`): what the sets must have been trained on; a set whose
        summary.json says another dataset or held-out split is refused (`stale="error"`) or scored
        with a warning (`"warn"`, evaluation.stale).
        """
        out = {}
        for name in scheme.classes:
            path = self.synthetic(generator, name)
            if not path.is_file():
                raise KinegenError(f"{path}: no synthetic set for class {name}; train it first "
                                   f"(python run.py -m class={','.join(scheme.classes)} profile={self.profile}"
                                   f" generator={generator} seed={self.seed})")
            if expect is not None:
                self.check_provenance(generator, name, expect, stale)
            out[name] = ProfileSet.load(path)
            if len(out[name]) < min_profiles:
                raise KinegenError(f"{path}: only {len(out[name])} usable synthetic profiles for class {name}, "
                                   f"fewer than the {min_profiles} the evaluation needs")
        return out

    def fingerprint(self, generator: str, scheme: Scheme) -> str:
        """A digest of a generator's synthetic sets (every class's file, in the scheme's order): two
        stages that read the same sets record the same one (the board shows stage=independent's
        cells only where it read the sets the benchmark scored)."""
        import hashlib

        digest = hashlib.sha1()
        for name in scheme.classes:
            path = self.synthetic(generator, name)
            digest.update(path.read_bytes() if path.is_file() else b"missing")
        return digest.hexdigest()[:16]

    # ---- cross-fitting over people (stage=crossfit)
    def crossfit_dir(self, generator: str) -> Path:
        return self.outputs / "crossfit" / self.profile / generator / f"seed{self.seed}"

    def load_crossfit(self, generator: str, scheme: Scheme, people: list[list[str]], expect: dict,
                      stale: str = "error") -> dict[int, dict[str, list]]:
        """People fold k >= 1 -> class -> the profiles of `generator` fitted without that fold's people;
        {} where stage=crossfit has not run. Sets cross-fitted over other folds or on other data (another
        split, other people_folds; `expect`: `Parts.provenance()`) are refused (`stale="error"`) or left
        out with a warning."""
        folder = self.crossfit_dir(generator)
        stamp = folder / "crossfit.json"
        if not stamp.is_file():
            return {}
        stored = json.loads(stamp.read_text())
        differs = [f"{k}: fitted on {stored.get(k, 'unrecorded')!r}, now {v!r}"
                   for k, v in {**expect, "people": people}.items() if stored.get(k) != v]
        if differs:
            msg = (f"{stamp}: cross-fitted on other data or other people folds ({'; '.join(differs)}); rerun python "
                   f"run.py stage=crossfit generator={generator} profile={self.profile} seed={self.seed}, or set "
                   "evaluation.stale=warn to leave it out")
            if stale == "error":
                raise KinegenError(msg)
            log.warning("%s (left out: evaluation.stale=warn)", msg)
            return {}
        out = {}
        for k in range(1, len(people)):
            data = ProfileSet.load(folder / f"fold{k}.npz")
            out[k] = {c: data.of_class(c).profiles for c in scheme.classes}
        return out

    def train_summary(self, generator: str, class_name: str) -> dict:
        path = self.train_dir(generator, class_name) / "summary.json"
        if not path.is_file():
            raise KinegenError(f"{path}: no finished training run here")
        return json.loads(path.read_text())

    def check_provenance(self, generator: str, class_name: str, expect: dict, stale: str = "error") -> None:
        """Refuse (or warn about) a trained set whose recorded data or split differs from `expect`."""
        if stale not in ("error", "warn"):
            raise KinegenError(f"field 'evaluation.stale': must be 'error' or 'warn', got {stale!r}")
        path = self.train_dir(generator, class_name) / "summary.json"
        recorded = json.loads(path.read_text()) if path.is_file() else {}
        differs = [f"{k}: trained on {recorded.get(k, 'unrecorded')!r}, now {v!r}" for k, v in expect.items()
                   if recorded.get(k) != v]
        if not differs:
            return
        message = (f"{path}: this synthetic set was trained on other data or another held-out split "
                   f"({'; '.join(differs)}); retrain it (python run.py class={class_name} generator={generator} "
                   f"profile={self.profile} seed={self.seed} force=true) or set evaluation.stale=warn to score it anyway")
        if stale == "error":
            raise KinegenError(message)
        log.warning("%s (scored anyway: evaluation.stale=warn)", message)

    def load_generator(self, generator: str, class_name: str):
        """The fitted generator (kinegen.generators.base.Generator) behind one class's synthetic set: from the
        class folder, or the joint model's folder (the run's summary.json says which)."""
        self.train_summary(generator, class_name)  # a located error where there is no finished run
        return load_model(self.train_dir(generator, class_name))

    def load_joint(self, generator: str):
        """The one fitted model of a joint generator (its class is recorded in fit.json)."""
        folder = self.joint_dir(generator)
        stamp = folder / "fit.json"
        if not stamp.is_file():
            raise KinegenError(f"{folder}: no fitted joint model of {generator} here; train it first "
                               f"(python run.py generator={generator} profile={self.profile} seed={self.seed})")
        return load_model(folder)

    # ---- robot, evaluation, samples
    def robot_dir(self, stage: str, generator: str) -> Path:
        """outputs/<replay|legibility>/<profile>/<generator>/seed<k>: robot outputs of one synthetic set."""
        return self.outputs / stage / self.profile / generator / f"seed{self.seed}"

    def legibility_metrics(self, generator: str) -> Path:
        return self.outputs / "legibility_metrics" / f"{self.profile}-{generator}-seed{self.seed}.json"

    def seed_file(self, generator: str) -> Path:
        return self.outputs / "evaluations" / self.profile / generator / f"seed{self.seed}.json"

    def seed_files(self, generator: str) -> list[Path]:
        return sorted((self.outputs / "evaluations" / self.profile / generator).glob("seed*.json"),
                      key=lambda p: int(p.stem[4:]))

    def samples_dir(self, generator: str, name: str) -> Path:
        return self.outputs / "samples" / self.profile / generator / f"seed{self.seed}" / name

    def report_dir(self) -> Path:
        return self.outputs / "report"

    def independent_file(self) -> Path:
        """outputs/independent/<profile>/seed<k>.json: stage=independent's second tests (and seed<k>.md)."""
        return self.outputs / "independent" / self.profile / f"seed{self.seed}.json"
