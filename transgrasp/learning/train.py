"""`transgrasp train segmenter|completer`: trains a learned model from a data set, on CPU.

Seeded; a progress bar with the loss; every `checkpoint_every` steps a checkpoint
(`MODEL.checkpoint`, with the optimiser and the random state) that a rerun with the same
settings resumes from; the validation loss on held-out scenes, the training curve
(`MODEL.png`) and a card (`MODEL.json`: the command's settings, the set, the machine, the
curve). The model file itself holds the weights and how they were made.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from perception.learned.frames import DEPTH_CENTRE, INPUTS
from perception.learned.weights import new_model, read_record, save_model
from transgrasp.learning.training_set import TrainingSet, load_training_set
from transgrasp.machine import machine
from transgrasp.version import code_version

INPUTS_OF = {"segmenter": ("rgb", "rgbd"), "completer": ("completion",)}
GLASS_WEIGHT = 10.0  # the completer's depth loss counts a glass pixel so many times another


class TrainingError(ValueError):
    """Settings that cannot train, or a checkpoint made with other settings."""


@dataclass(frozen=True)
class TrainConfig:
    """What one training run does: `steps` batches of `batch` frames, Adam at
    `learning_rate` (warmed up, then cosine-decayed), `validation_share` of the scenes held out.
    `init`: a model file or shipped model's name whose weights it starts from (fine-tuning,
    e.g. the shipped segmenter on another sensor's frames); its kind, inputs and widths
    must be this run's."""

    kind: str = "segmenter"
    inputs: str = "rgb"
    steps: int = 1500
    batch: int = 8
    learning_rate: float = 3e-3
    seed: int = 0
    validation_share: float = 0.05
    checkpoint_every: int = 100
    widths: tuple[int, ...] = (16, 24, 32, 48, 64)
    init: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in INPUTS_OF:
            raise TrainingError(f"kind must be one of {tuple(INPUTS_OF)}, got {self.kind!r}")
        if self.inputs not in INPUTS_OF[self.kind]:
            raise TrainingError(f"a {self.kind} takes inputs {INPUTS_OF[self.kind]}, got "
                                f"{self.inputs!r}")
        for name in ("steps", "batch", "checkpoint_every"):
            if getattr(self, name) < 1:
                raise TrainingError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not 0 < self.validation_share < 1:
            raise TrainingError(f"validation_share must be in (0, 1), got "
                                f"{self.validation_share}")
        object.__setattr__(self, "widths", tuple(self.widths))


def batch_tensors(data: TrainingSet, index: np.ndarray, inputs: str,
                  rng: np.random.Generator | None = None) -> dict[str, torch.Tensor]:
    """Inputs and targets of frames `index`; with `rng`, each flipped left-right at random
    and its colour's brightness scaled by 0.8–1.25."""
    rgb = data.rgb[index].astype(np.float32)
    depth, inpainted = data.depth[index], data.inpainted[index]
    ideal, glass, contact = data.ideal[index], data.labels[index] > 0, data.contact[index]
    if rng is not None:
        rgb *= rng.uniform(0.8, 1.25, (len(index), 1, 1, 1)).astype(np.float32)
        flip = rng.random(len(index)) < 0.5
        for array in (rgb, depth, inpainted, ideal, glass, contact):
            array[flip] = array[flip][:, :, ::-1]
    colour = np.clip(rgb, 0, 255).transpose(0, 3, 1, 2) / 255.0 - 0.5
    valid = np.isfinite(depth) & (depth > 0)
    if inputs == "rgb":
        x = colour
    else:
        seen = inpainted if inputs == "completion" else np.where(valid, depth, DEPTH_CENTRE)
        x = np.concatenate([colour, (seen - DEPTH_CENTRE)[:, None],
                            valid[:, None].astype(np.float32)], axis=1)
    truth = np.isfinite(ideal)
    return {"x": torch.from_numpy(np.ascontiguousarray(x, np.float32)),
            "glass": torch.from_numpy(glass.astype(np.float32)),
            "contact": torch.from_numpy(contact.astype(np.float32)),
            "correction": torch.from_numpy(np.where(truth, ideal - inpainted, 0).astype(np.float32)),
            "truth": torch.from_numpy(truth.astype(np.float32))}


def _dice(logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    probability = torch.sigmoid(logits)
    overlap = (probability * target).sum(dim=(1, 2))
    return (1 - (2 * overlap + 1) / (probability.sum(dim=(1, 2)) + target.sum(dim=(1, 2)) + 1)).mean()


def loss_of(kind: str, output: torch.Tensor, batch: dict[str, torch.Tensor]) -> torch.Tensor:
    """Segmenter: cross-entropy and Dice on glass, cross-entropy on outlines. Completer:
    the depth correction's smooth L1 in cm (glass pixels `GLASS_WEIGHT` times) and
    cross-entropy on glass."""
    bce = nn.functional.binary_cross_entropy_with_logits
    glass = batch["glass"]
    if kind == "segmenter":
        return (bce(output[:, 0], glass, pos_weight=torch.tensor(3.0))
                + _dice(output[:, 0], glass)
                + bce(output[:, 1], batch["contact"], pos_weight=torch.tensor(5.0)))
    weight = batch["truth"] * (1 + (GLASS_WEIGHT - 1) * glass)
    error = nn.functional.smooth_l1_loss(100 * output[:, 0], 100 * batch["correction"],
                                         reduction="none", beta=1.0)
    return (error * weight).sum() / weight.sum() + bce(output[:, 1], glass)


def learning_rate(config: TrainConfig, step: int) -> float:
    """A linear warm-up over the first 5 % of the steps, then a cosine decay to 2 %."""
    warm = max(1, round(0.05 * config.steps))
    if step < warm:
        return config.learning_rate * (step + 1) / warm
    done = (step - warm) / max(1, config.steps - warm)
    return config.learning_rate * (0.02 + 0.98 * 0.5 * (1 + float(np.cos(np.pi * done))))


def validation_loss(model: nn.Module, data: TrainingSet, config: TrainConfig) -> float:
    model.eval()
    losses = []
    with torch.inference_mode():
        for start in range(0, len(data), config.batch):
            index = np.arange(start, min(start + config.batch, len(data)))
            batch = batch_tensors(data, index, config.inputs)
            losses.append(float(loss_of(config.kind, model(batch["x"]), batch)) * len(index))
    model.train()
    return float(np.sum(losses) / len(data))


def initial_weights(config: TrainConfig) -> dict:
    """The state of `config.init`, checked against the network `config` trains."""
    from perception.learned.weights import load_model

    model, inputs, _ = load_model(config.init, config.kind)
    if inputs != config.inputs or tuple(model.spec.widths) != config.widths:
        raise TrainingError(f"init {config.init} is a {config.kind} on {inputs} with widths "
                            f"{tuple(model.spec.widths)}; this run trains one on "
                            f"{config.inputs} with widths {config.widths}")
    return model.state_dict()


def settings_of(config: TrainConfig, data_dir: Path) -> dict:
    manifest = json.loads((data_dir / "dataset.json").read_text())
    return {"train": asdict(config) | {"widths": list(config.widths)},
            "data": {"path": str(data_dir), "settings": manifest.get("settings"),
                     "scene_ids": manifest.get("scene_ids"),
                     "images": manifest.get("images")}}


def plot_curve(history: list[dict], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(5, 3.2), dpi=100)
    steps = [h["step"] for h in history]
    axis.plot(steps, [h["train_loss"] for h in history], label="training")
    axis.plot(steps, [h["validation_loss"] for h in history], label="validation (held-out scenes)")
    axis.set_xlabel("step")
    axis.set_ylabel("loss")
    axis.set_yscale("log")
    axis.set_title(title, fontsize=9)
    axis.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def train(config: TrainConfig, data_dir: Path | str, out: Path | str,
          progress: Callable[[int, float], object] | None = None,
          reading: Callable[[int], object] | None = None, minutes: float | None = None,
          restart: bool = False, command: str = "") -> dict:
    """Trains (or resumes) a model into `out`; returns its card. `progress(steps, loss)`
    after each step, `reading(images)` while the set is read; `minutes` stops (and
    checkpoints) after so long, to resume later."""
    data_dir, out = Path(data_dir), Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    checkpoint = out.with_name(out.name + ".checkpoint")
    settings = settings_of(config, data_dir)
    torch.manual_seed(config.seed)
    model = new_model(config.kind, config.inputs, config.widths)
    optimiser = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
    rng = np.random.default_rng(config.seed)
    step, history, seconds = 0, [], 0.0
    if config.init is not None:
        model.load_state_dict(initial_weights(config))
    if checkpoint.is_file() and not restart:
        record = read_record(checkpoint)
        if record["meta"]["settings"] != settings:
            raise TrainingError(f"{checkpoint} was made with other settings; --restart trains "
                                f"afresh")
        model.load_state_dict(record["state"])
        optimiser.load_state_dict(record["optimiser"])
        rng.bit_generator.state = json.loads(record["rng"])
        torch.set_rng_state(record["torch_rng"])
        step, history, seconds = record["step"], record["meta"]["history"], record["meta"]["seconds"]
    data = load_training_set(data_dir, reading)
    training, validation = data.split(config.validation_share)
    model.train()
    started, running = time.perf_counter(), []

    def meta() -> dict:
        return {"command": command, "settings": settings, "history": history, "seconds": seconds + time.perf_counter() - started,
                "step": step, "frames": {"training": len(training), "validation": len(validation)},
                "validation_scenes": sorted(set(map(int, validation.scene_ids))),
                "code": code_version(), "machine": machine()}

    def save_checkpoint() -> None:
        save_model(checkpoint, model, config.kind, config.inputs, meta(), {
            "optimiser": optimiser.state_dict(),
            "rng": json.dumps(rng.bit_generator.state), "torch_rng": torch.get_rng_state(),
            "step": step})

    while step < config.steps:
        index = rng.choice(len(training), config.batch, replace=False)
        batch = batch_tensors(training, index, config.inputs, rng)
        loss = loss_of(config.kind, model(batch["x"]), batch)
        for group in optimiser.param_groups:
            group["lr"] = learning_rate(config, step)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        step += 1
        running.append(loss.item())
        if progress is not None:
            progress(step, running[-1])
        if step % config.checkpoint_every == 0 or step == config.steps:
            history.append({"step": step, "train_loss": float(np.mean(running)),
                            "validation_loss": validation_loss(model, validation, config)})
            running = []
            save_checkpoint()
            if minutes is not None and time.perf_counter() - started > 60 * minutes:
                break
    card = meta()
    if step >= config.steps:
        save_model(out, model, config.kind, config.inputs, card)
        plot_curve(history, out.with_suffix(".png"),
                   f"{config.kind} ({config.inputs}): {len(training)} frames, {step} steps")
        out.with_suffix(".json").write_text(json.dumps(card, indent=1) + "\n")
    return card
