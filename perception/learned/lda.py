"""The thesis's LDA method (§3.2, after Fritz et al. 2009): glass from colour alone by the
latent structure of its local patches. Dense SIFT descriptors (OpenCV) are taken as
documents whose words are the descriptor's bins, Latent Dirichlet Allocation
(topics fitted by scikit-learn) gives each patch its topic mixture, and a patch classifier (logistic
regression) on that mixture and its neighbours' says whether the patch is glass; glass
patches joined make the candidates. The fitted model is stored as arrays (npz)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy import special

from perception.detection import Detection, make_candidate
from perception.learned.frames import NET_SIZE, downsampled

GRID_PX = 6  # px between patch centres at 320×240
PATCH_PX = 16.0  # SIFT patch size at 320×240
WORD_SCALE = 50.0  # a descriptor (unit length) times this is its bins' counts


def dense_sift(rgb: np.ndarray) -> tuple[np.ndarray, tuple[int, int]]:
    """(rows·cols, 128) SIFT descriptors on a grid over a frame at `NET_SIZE`, the grid's
    (rows, cols)."""
    grey = cv2.cvtColor(np.asarray(rgb, np.uint8), cv2.COLOR_RGB2GRAY)
    ys = np.arange(GRID_PX // 2, grey.shape[0], GRID_PX)
    xs = np.arange(GRID_PX // 2, grey.shape[1], GRID_PX)
    points = [cv2.KeyPoint(float(x), float(y), PATCH_PX) for y in ys for x in xs]
    _, descriptors = cv2.SIFT_create().compute(grey, points)
    return descriptors.astype(np.float32), (len(ys), len(xs))


def words(descriptors: np.ndarray) -> np.ndarray:
    """Descriptors as LDA's word counts (non-negative, each summing to about `WORD_SCALE`)."""
    norms = np.linalg.norm(descriptors, axis=1, keepdims=True) + 1e-6
    return descriptors / norms * WORD_SCALE


def with_neighbours(topics: np.ndarray, grid: tuple[int, int]) -> np.ndarray:
    """Each patch's topic mixture beside the mean of its 5×5 neighbourhood's."""
    field = topics.reshape(*grid, -1)
    around = cv2.blur(field, (5, 5), borderType=cv2.BORDER_REFLECT)
    return np.concatenate([field, around], axis=-1).reshape(len(topics), -1)


@dataclass
class LdaModel:
    """Topics (k, 128) with LDA's document prior, and the patch classifier's weights."""

    topics: np.ndarray
    doc_topic_prior: float
    weights: np.ndarray
    bias: float
    mean: np.ndarray  # the classifier's input standardisation
    scale: np.ndarray

    def save(self, path: Path, meta: str = "") -> None:
        np.savez_compressed(path, topics=self.topics, doc_topic_prior=self.doc_topic_prior,
                            weights=self.weights, bias=self.bias, mean=self.mean,
                            scale=self.scale, meta=np.asarray(meta))

    @classmethod
    def load(cls, path: Path) -> "LdaModel":
        with np.load(path) as stored:
            return cls(stored["topics"], float(stored["doc_topic_prior"]), stored["weights"],
                       float(stored["bias"]), stored["mean"], stored["scale"])

    def mixtures(self, counts: np.ndarray, max_iterations: int = 100,
                 tolerance: float = 1e-3) -> np.ndarray:
        """Each document's topic mixture with the topics fixed: LDA's variational E-step as
        scikit-learn's `LatentDirichletAllocation.transform` runs it (each document updated
        until its mean change is below `tolerance`), for all documents at once: scikit-learn
        steps through them one by one, about 0.7 ms each, so a frame's patches would take
        seconds. The tests compare the two."""
        log_beta = special.digamma(self.topics) - special.digamma(
            self.topics.sum(axis=1, keepdims=True))
        beta = np.exp(log_beta)  # (k, words)
        counts = np.asarray(counts, np.float64)
        gamma = np.ones((len(counts), len(self.topics)))
        active = np.arange(len(counts))
        theta = np.exp(special.digamma(gamma) - special.digamma(gamma.sum(axis=1, keepdims=True)))
        for _ in range(max_iterations):
            if not len(active):
                break
            norm = theta[active] @ beta + np.finfo(float).eps
            updated = theta[active] * ((counts[active] / norm) @ beta.T) + self.doc_topic_prior
            change = np.abs(updated - gamma[active]).mean(axis=1)
            gamma[active] = updated
            theta[active] = np.exp(special.digamma(updated)
                                   - special.digamma(updated.sum(axis=1, keepdims=True)))
            active = active[change >= tolerance]
        return gamma / gamma.sum(axis=1, keepdims=True)

    def patch_probabilities(self, rgb: np.ndarray) -> np.ndarray:
        """P(glass) per grid patch of a frame at `NET_SIZE`, (rows, cols)."""
        descriptors, grid = dense_sift(rgb)
        features = with_neighbours(self.mixtures(words(descriptors)), grid)
        logits = ((features - self.mean) / self.scale) @ self.weights + self.bias
        return (1.0 / (1.0 + np.exp(-logits))).reshape(grid).astype(np.float32)


class LdaDetector:
    """A `perception.Detector` from colour alone: the glass patches' probability map at
    `threshold`, its connected regions of at least `min_area` px (of 640×480) the
    candidates. `weights`: an npz from `transgrasp train lda`, or the shipped "lda"."""

    def __init__(self, weights: str | Path = "lda", threshold: float = 0.5,
                 min_area: int = 300) -> None:
        from perception.learned.weights import SHIPPED

        path = SHIPPED / "lda.npz" if str(weights) == "lda" else Path(weights)
        if not path.is_file():
            from perception.learned.weights import WeightsError

            raise WeightsError(f"no LDA model file {path}; train one with `transgrasp train "
                               f"lda` (docs/learning.md)")
        self.model = LdaModel.load(path)
        self.threshold, self.min_area = threshold, min_area

    def __call__(self, rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> Detection:
        clock = time.perf_counter()
        small, _ = downsampled(rgb, depth)
        patches = self.model.patch_probabilities(small)
        height, width = depth.shape
        probability = cv2.resize(patches, (width, height), interpolation=cv2.INTER_LINEAR)
        count, labels = cv2.connectedComponents((probability > self.threshold).astype(np.uint8))
        min_area = self.min_area * width * height / (640 * 480)
        candidates = []
        for label in range(1, count):
            mask = labels == label
            if mask.sum() >= min_area:
                candidates.append(make_candidate(mask, {
                    "glass_probability": float(probability[mask].mean())}))
        return Detection(candidates=tuple(candidates), rejected=(),
                         timings={"lda": time.perf_counter() - clock})
