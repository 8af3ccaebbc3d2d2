"""A trained model's file: what it is (segmenter or completer), what it is fed, its network
and weights, and how it was made. The trained models ship in `perception/learned/weights/`."""

from __future__ import annotations

from pathlib import Path

import torch

from perception.learned.frames import INPUTS
from perception.learned.network import NetworkSpec, UNet

KINDS = ("segmenter", "completer")
SHIPPED = Path(__file__).with_name("weights")
SHIPPED_NAMES = {"segmenter_rgb": ("segmenter", "rgb"), "segmenter_rgbd": ("segmenter", "rgbd"),
                 "segmenter_rgb_raytraced": ("segmenter", "rgb"),
                 "segmenter_rgbd_raytraced": ("segmenter", "rgbd"),
                 "completer": ("completer", "completion"),
                 "completer_raytraced": ("completer", "completion")}


class WeightsError(ValueError):
    """A model file that is missing, unreadable, or of another kind than asked for."""


def outputs_of(kind: str) -> int:
    """Channels a model of `kind` predicts: glass and glass-contact logits (segmenter); a depth
    correction in m and a glass logit (completer)."""
    if kind not in KINDS:
        raise ValueError(f"model kind must be one of {KINDS}, got {kind!r}")
    return 2


def new_model(kind: str, inputs: str, widths: tuple[int, ...] | None = None) -> UNet:
    """An untrained network for `kind` fed `inputs` (`frames.INPUTS`)."""
    if inputs not in INPUTS:
        raise ValueError(f"inputs must be one of {tuple(INPUTS)}, got {inputs!r}")
    extra = {} if widths is None else {"widths": tuple(widths)}
    return UNet(NetworkSpec(INPUTS[inputs], outputs_of(kind), **extra))


def save_model(path: Path, model: UNet, kind: str, inputs: str, meta: dict,
               extra: dict | None = None) -> None:
    """Writes `model` to `path` atomically (a training checkpoint adds `extra`)."""
    path = Path(path)
    record = {"kind": kind, "inputs": inputs, "spec": model.spec.to_dict(),
              "state": model.state_dict(), "meta": meta, **(extra or {})}
    temporary = path.with_name(path.name + ".partial")
    torch.save(record, temporary)
    temporary.replace(path)


def read_record(path: Path) -> dict:
    """The file's whole record (checked: a TransGrasp model)."""
    path = Path(path)
    if not path.is_file():
        raise WeightsError(f"no model file {path}")
    try:
        record = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:
        raise WeightsError(f"{path} is not a readable model file: {error}") from error
    if not isinstance(record, dict) or not {"kind", "inputs", "spec", "state"} <= set(record):
        raise WeightsError(f"{path} is not a TransGrasp model file")
    return record


def load_model(path: Path | str, kind: str) -> tuple[UNet, str, dict]:
    """The network in `path` (a file, or a shipped model's name: `SHIPPED_NAMES`), in
    evaluation mode, with its input kind and how it was made; it must be a `kind` model."""
    path = shipped_path(path) if str(path) in SHIPPED_NAMES else Path(path)
    record = read_record(path)
    if record["kind"] != kind:
        raise WeightsError(f"{path} holds a {record['kind']}, not a {kind}")
    spec = record["spec"]
    model = UNet(NetworkSpec(spec["inputs"], spec["outputs"], tuple(spec["widths"])))
    model.load_state_dict(record["state"])
    return model.eval(), record["inputs"], record.get("meta", {})


def shipped_path(name: str) -> Path:
    """The shipped model `name`'s file; a clear error where it is absent."""
    path = SHIPPED / f"{name}.pt"
    if not path.is_file():
        raise WeightsError(f"the shipped model {name!r} is missing ({path}); train it with "
                           f"`transgrasp train` (docs/learning.md)")
    return path
