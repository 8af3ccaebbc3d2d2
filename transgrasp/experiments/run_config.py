"""What every experiment's configuration has: how many scenes, from which seed, at which
frame size; checked once, and named in default file names."""

from __future__ import annotations

from dataclasses import dataclass

from transgrasp_env.sensors.kinect_config import SENSOR_MODELS


@dataclass(frozen=True)
class RunConfig:
    """`scenes` seeds from `seed_start`, frames of `width`×`height` from the `sensor`
    ("fast" or "raytraced", `KinectConfig.model`)."""

    scenes: int = 60
    seed_start: int = 0
    width: int = 640
    height: int = 480
    sensor: str = "fast"

    def __post_init__(self) -> None:
        if self.scenes < 1:
            raise ValueError(f"scenes must be at least 1, got {self.scenes}")
        if self.seed_start < 0:
            raise ValueError(f"seed_start must be non-negative, got {self.seed_start}")
        if self.sensor not in SENSOR_MODELS:
            raise ValueError(f"sensor must be one of {', '.join(SENSOR_MODELS)}, got {self.sensor!r}")
        for name in ("width", "height"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")

    @property
    def stem_suffix(self) -> str:
        """'_seeds_<S>', '_<W>x<H>' where the size is not the Kinect's 640×480, and
        '_raytraced' for the ray-traced sensor."""
        size = "" if (self.width, self.height) == (640, 480) else f"_{self.width}x{self.height}"
        sensor = "" if self.sensor == "fast" else f"_{self.sensor}"
        return f"_seeds_{self.seed_start}{size}{sensor}"
