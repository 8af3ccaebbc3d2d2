"""Fits the thesis's LDA detector (`perception.learned.lda`) on a data set: topics from a
balanced sample of glass and other patches' SIFT descriptors, then the patch classifier on
every patch of a sample of frames; scored on the held-out scenes' patches."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception.learned.lda import GRID_PX, LdaModel, dense_sift, with_neighbours, words
from transgrasp.learning.training_set import TrainingSet, load_training_set
from transgrasp.machine import machine
from transgrasp.version import code_version


@dataclass(frozen=True)
class LdaConfig:
    """`topics` latent topics fitted on `topic_patches` descriptors (half glass); the
    classifier on the patches of `classifier_frames` frames."""

    topics: int = 16
    topic_patches: int = 8000
    topic_iterations: int = 10
    classifier_frames: int = 200
    seed: int = 0
    validation_share: float = 0.05


def _patches(data: TrainingSet, index: np.ndarray, progress: Callable[[int], object] | None
             ) -> tuple[list[np.ndarray], list[np.ndarray], tuple[int, int]]:
    counts, labels, grid = [], [], (0, 0)
    for i in index:
        descriptors, grid = dense_sift(data.rgb[i])
        centre = GRID_PX // 2
        glass = data.labels[i][centre::GRID_PX, centre::GRID_PX][:grid[0], :grid[1]] > 0
        counts.append(words(descriptors))
        labels.append(glass.ravel())
        if progress is not None:
            progress(1)
    return counts, labels, grid


def fit_lda(config: LdaConfig, data_dir: Path | str, out: Path | str,
            progress: Callable[[int], object] | None = None, command: str = "") -> dict:
    """Fits the model, writes it to `out` (npz) with its card (`.json`); returns the card."""
    from sklearn.decomposition import LatentDirichletAllocation
    from sklearn.linear_model import LogisticRegression

    started = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    training, validation = load_training_set(data_dir).split(config.validation_share)
    chosen = rng.choice(len(training), min(config.classifier_frames, len(training)),
                        replace=False)
    counts, labels, grid = _patches(training, chosen, progress)
    every, glass = np.concatenate(counts), np.concatenate(labels)
    half = config.topic_patches // 2
    sample = np.concatenate([rng.choice(np.flatnonzero(glass), min(half, glass.sum())),
                             rng.choice(np.flatnonzero(~glass), half)])
    lda = LatentDirichletAllocation(n_components=config.topics, learning_method="batch",
                                    max_iter=config.topic_iterations,
                                    random_state=config.seed)
    lda.fit(every[sample])
    model = LdaModel(lda.components_, float(lda.doc_topic_prior_), np.zeros(1), 0.0,
                     np.zeros(1), np.ones(1))
    features = np.concatenate([with_neighbours(model.mixtures(c), grid) for c in counts])
    mean, scale = features.mean(axis=0), features.std(axis=0) + 1e-6
    classifier = LogisticRegression(max_iter=500).fit((features - mean) / scale, glass)
    model = LdaModel(lda.components_, float(lda.doc_topic_prior_), classifier.coef_[0],
                     float(classifier.intercept_[0]), mean, scale)
    held_counts, held_labels, _ = _patches(validation, np.arange(len(validation)), progress)
    truth = np.concatenate(held_labels)
    predicted = np.concatenate([
        ((with_neighbours(model.mixtures(c), grid) - mean) / scale) @ model.weights
        + model.bias > 0 for c in held_counts])
    card = {"command": command, "settings": asdict(config), "data": str(data_dir),
            "validation_patches": {"glass_recall": float(predicted[truth].mean()),
                                   "glass_precision": float(truth[predicted].mean())
                                   if predicted.any() else 0.0,
                                   "patches": int(len(truth))},
            "frames": {"classifier": len(chosen), "validation": len(validation)},
            "seconds": time.perf_counter() - started, "code": code_version(),
            "machine": machine()}
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    model.save(out, json.dumps(card))
    out.with_suffix(".json").write_text(json.dumps(card, indent=1) + "\n")
    return card
