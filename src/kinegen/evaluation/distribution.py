"""A. Data distribution: PCA and t-SNE (openTSNE) embeddings of flattened, zero-padded profiles."""

from __future__ import annotations

import numpy as np
from openTSNE import TSNE
from sklearn.decomposition import PCA

from kinegen.data.preprocessing import pad_to_longest


def flatten_pair(real: list[np.ndarray], synthetic: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Both sets zero-padded to one common length (time flattened, as the paper)."""
    x, _ = pad_to_longest(list(real) + list(synthetic))
    return x[: len(real)], x[len(real):]


def pca_pair(real: np.ndarray, synthetic: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """PCA fit on real, synthetic projected into the same two components."""
    pca = PCA(2).fit(real)
    return pca.transform(real), pca.transform(synthetic)


def _tsne(n: int, seed: int, perplexity: float, iterations: int = 500) -> TSNE:
    """openTSNE with its defaults at `iterations` = 500 (250 early-exaggeration iterations, then 500);
    fewer for a quick look (the smoke profile), early exaggeration for half as many (25 to 250)."""
    early = min(250, max(25, int(iterations) // 2))
    return TSNE(n_components=2, perplexity=min(perplexity, max(2.0, (n - 1) / 3)), random_state=seed,
                early_exaggeration_iter=early, n_iter=int(iterations),
                n_jobs=-1, verbose=False)  # every core: the evaluation runs alone


def tsne_joint(real: np.ndarray, synthetic: np.ndarray, seed: int = 0, perplexity: float = 30.0,
               iterations: int = 500):
    """One t-SNE of both sets together (the paper's plots)."""
    emb = np.asarray(_tsne(len(real) + len(synthetic), seed, perplexity, iterations).fit(np.vstack([real, synthetic])))
    return emb[: len(real)], emb[len(real):]
