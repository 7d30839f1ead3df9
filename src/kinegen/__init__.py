"""kinegen: property-aware transport motions from human velocity profiles.

`kinegen.load(folder)` gives a trained generator to sample from in a running program
(kinegen.api); everything else runs through `python run.py` (Hydra).
"""

__version__ = "0.1.0"


def load(path, seed: int = 0):
    """A trained generator from outputs/train/<profile>/<generator> (kinegen.api.load); imported
    on first use, so `import kinegen` stays light."""
    from kinegen.api import load as _load

    return _load(path, seed)
