"""Behaviour cloning from the expert's Minari demonstrations (`transgrasp train bc`).

The lifted episodes of one or more sets `transgrasp demos` wrote, as (features, action)
pairs (`policies.cloned.state_features`); an MLP fitted to them with mean-squared error
(Adam, seeded, a progress bar, a checkpoint it resumes from, a validation split by
episode). The model file holds the weights, the feature normalisation and a card (data,
steps, losses, command).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from policies.cloned import batch_features
from transgrasp.learning.demos import DemoError, minari_path
from transgrasp.version import code_version


@dataclass(frozen=True)
class BCConfig:
    steps: int = 20000
    batch: int = 256
    learning_rate: float = 1e-3
    hidden: int = 256
    seed: int = 0
    validation_share: float = 0.1  # of the episodes
    checkpoint_every: int = 1000

    def __post_init__(self) -> None:
        for name in ("steps", "batch", "hidden", "checkpoint_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not 0.0 <= self.validation_share < 0.5:
            raise ValueError(f"validation_share must be in [0, 0.5), got {self.validation_share}")


def lifted_episodes(stores: Sequence[Path]) -> list[tuple[np.ndarray, np.ndarray]]:
    """(features (T, F), actions (T, A)) of every lifted episode in the Minari stores."""
    import minari

    episodes = []
    for store in stores:
        with minari_path(store):
            ids = list(minari.list_local_datasets())
            if not ids:
                raise DemoError(f"{store} holds no Minari data set: write one with "
                                f"`transgrasp demos --out {store}`")
            for dataset_id in ids:
                dataset = minari.load_dataset(dataset_id)
                if dataset.spec.env_spec.kwargs.get("obs_mode") != "state":
                    raise DemoError(f"{dataset_id} in {store} holds "
                                    f"{dataset.spec.env_spec.kwargs.get('obs_mode')} observations; "
                                    f"the cloned MLP reads state observations")
                for episode in dataset.iterate_episodes():
                    if episode.terminations[-1] and episode.rewards[-1] > 0:
                        features = batch_features(episode.observations)[:-1]
                        episodes.append((features, np.asarray(episode.actions, np.float32)))
    if not episodes:
        raise DemoError(f"no lifted episode in {', '.join(map(str, stores))}")
    return episodes


def train_bc(config: BCConfig, stores: Sequence[Path], out: Path,
             progress: Callable[[int, float], object] | None = None,
             restart: bool = False, command: str = "") -> dict:
    """Fits the MLP; writes `out` (.pt) and returns its card."""
    import torch

    from policies.cloned_network import ClonedMLP

    out = Path(out)
    if out.suffix != ".pt":
        raise ValueError(f"a cloned policy is a .pt file, got {out}")
    start = time.perf_counter()
    episodes = lifted_episodes(stores)
    rng = np.random.default_rng(config.seed)
    order = rng.permutation(len(episodes))
    held = max(1, int(round(config.validation_share * len(episodes)))) \
        if config.validation_share > 0 and len(episodes) > 1 else 0
    validation = [episodes[i] for i in order[:held]]
    training = [episodes[i] for i in order[held:]]
    x = np.concatenate([f for f, _ in training])
    y = np.concatenate([a for _, a in training])
    mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-6
    torch.manual_seed(config.seed)
    network = ClonedMLP(x.shape[1], y.shape[1], config.hidden)
    optimiser = torch.optim.Adam(network.parameters(), lr=config.learning_rate)
    checkpoint = out.with_suffix(".checkpoint")
    step, history = 0, []
    if checkpoint.exists() and not restart:
        saved = torch.load(checkpoint, map_location="cpu", weights_only=False)
        if {**saved["config"], "steps": None} != {**asdict(config), "steps": None}:
            raise ValueError(f"{checkpoint} was trained with {saved['config']} (only --steps "
                             f"may change to go on); pass --restart")
        network.load_state_dict(saved["weights"])
        optimiser.load_state_dict(saved["optimiser"])
        step, history = saved["step"], saved["history"]
        torch.set_rng_state(saved["torch_rng"])
        rng.bit_generator.state = saved["numpy_rng"]
    inputs = torch.from_numpy((x - mean) / scale)
    targets = torch.from_numpy(y)
    if validation:
        vx = torch.from_numpy((np.concatenate([f for f, _ in validation]) - mean) / scale)
        vy = torch.from_numpy(np.concatenate([a for _, a in validation]))
    loss_value = float("nan")
    while step < config.steps:
        batch = torch.from_numpy(rng.integers(0, len(inputs), config.batch))
        loss = torch.nn.functional.mse_loss(network(inputs[batch]), targets[batch])
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        step += 1
        loss_value = float(loss.detach())
        if step % config.checkpoint_every == 0 or step == config.steps:
            with torch.no_grad():
                validation_loss = float(torch.nn.functional.mse_loss(network(vx), vy)) \
                    if validation else float("nan")
            history.append({"step": step, "loss": loss_value, "validation_loss": validation_loss})
            torch.save({"config": asdict(config), "weights": network.state_dict(),
                        "optimiser": optimiser.state_dict(), "step": step, "history": history,
                        "torch_rng": torch.get_rng_state(),
                        "numpy_rng": rng.bit_generator.state}, checkpoint)
        if progress is not None:
            progress(step, loss_value)
    card = {"kind": "bc_mlp", "config": asdict(config), "step": step, "history": history,
            "episodes": {"training": len(training), "validation": len(validation)},
            "transitions": int(len(x)), "data": [str(s) for s in stores],
            "seconds": time.perf_counter() - start, "code": code_version(), "command": command}
    torch.save({"inputs": int(x.shape[1]), "actions": int(y.shape[1]), "hidden": config.hidden,
                "weights": network.state_dict(), "mean": mean, "scale": scale, "card": card}, out)
    out.with_suffix(".json").write_text(json.dumps(card, indent=2) + "\n")
    return card
