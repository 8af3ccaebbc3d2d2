"""The one network every learned method uses: a small U-Net (an encoder of pooled stages, a
decoder that upsamples and joins each stage's features). Its input is first folded 2×2
into channels (pixel unshuffle) and its output unfolded, so a 320×240 frame runs at
160×120 inside: tens of milliseconds on one CPU core."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass(frozen=True)
class NetworkSpec:
    """`inputs` channels in, `outputs` channels out, `widths` channels per stage (each stage
    halves the resolution after the first)."""

    inputs: int
    outputs: int
    widths: tuple[int, ...] = (16, 24, 32, 48, 64)

    def __post_init__(self) -> None:
        if self.inputs < 1 or self.outputs < 1 or len(self.widths) < 2 or min(self.widths) < 1:
            raise ValueError(f"a network needs inputs, outputs ≥ 1 and ≥ 2 stage widths, got "
                             f"{self}")
        object.__setattr__(self, "widths", tuple(int(w) for w in self.widths))

    def to_dict(self) -> dict:
        return asdict(self) | {"widths": list(self.widths)}


def _block(channels_in: int, channels_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(channels_in, channels_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(channels_out), nn.ReLU(inplace=True),
        nn.Conv2d(channels_out, channels_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(channels_out), nn.ReLU(inplace=True))


class UNet(nn.Module):
    """The fold; encoder stages (max-pool, two 3×3 convolutions); a decoder of bilinear
    upsampling, the skip joined, two convolutions; a 1×1 head; the unfold."""

    def __init__(self, spec: NetworkSpec) -> None:
        super().__init__()
        self.spec = spec
        widths = spec.widths
        self.down = nn.ModuleList([_block(4 * spec.inputs, widths[0])] + [
            _block(a, b) for a, b in zip(widths[:-1], widths[1:])])
        self.up = nn.ModuleList([_block(b + a, a) for a, b in zip(widths[:-1], widths[1:])])
        self.head = nn.Conv2d(widths[0], 4 * spec.outputs, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = nn.functional.pixel_unshuffle(x, 2)
        skips = []
        for index, stage in enumerate(self.down):
            x = stage(x if index == 0 else nn.functional.max_pool2d(x, 2))
            skips.append(x)
        for stage, skip in zip(reversed(self.up), reversed(skips[:-1])):
            x = nn.functional.interpolate(x, size=skip.shape[-2:], mode="bilinear",
                                          align_corners=False)
            x = stage(torch.cat([x, skip], dim=1))
        return nn.functional.pixel_shuffle(self.head(x), 2)
