"""Parameters of the ray-traced Kinect v1 (`KinectConfig(model="raytraced")`).

The geometry is the Kinect v1's: projector, colour camera and IR camera on one line, the
projector 7.5 cm from the IR camera (`KinectConfig.baseline`), the colour camera 2.5 cm
from the IR camera between the two. Pixel sizes are pixels of the rendered image: the dot
pattern has one dot per `dot_spacing_px`² pixels at any resolution, so a 9×9 matching
window always holds about nine dots.
"""

from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass(frozen=True)
class RaytraceConfig:
    """Every knob of the ray-traced sensor."""

    colour_to_ir: float = -0.025  # m along the colour camera's optical +x to the IR camera
    # projector: a fixed pseudo-random dot pattern at 830 nm
    pattern_seed: int = 830
    dot_spacing_px: float = 3.0  # one dot per cell of this size (jittered grid)
    dot_sigma_px: float = 0.6  # angular radius (σ) of one dot, in pixels of the IR camera
    beams_per_dot: int = 2  # rays traced per dot (Fresnel splits them at glass)
    max_bounces: int = 8  # specular events (glass, mirror) followed per ray
    ir_samples: int = 4  # IR camera rays per pixel, stratified (a square number)
    # IR camera: exposure, noise
    ir_gain: float = 240.0  # grey level of a dot's peak on a white wall at 1 m
    ir_shot_noise: float = 0.4  # photon noise: σ² = this · grey level
    ir_read_noise: float = 1.5  # grey levels
    # depth: correlation with the reference image of a wall at `reference_distance`
    reference_distance: float = 1.0  # m
    window_px: int = 9
    min_score: float = 0.75  # ZNCC below this: no reading (a weak match); the lowest that
    # keeps wrong readings (> 10 cm off) on diffuse surfaces under 0.1 %
    uniqueness: float = 0.9  # a second peak above this share of the best: no reading
    # colour camera
    colour_samples: int = 12
    colour_max_depth: int = 12
    # MuJoCo's lamps do not fade with distance; Mitsuba's do: a lamp of MuJoCo diffuse 1.0
    # becomes a spot of this intensity, about as bright on the table ~2.3 m away
    lamp_power: float = 3.0
    lamp_radius: float = 0.25  # m: a ceiling lamp's diffuser
    ceiling_radius: float = 1.0  # m: a directional light as a ceiling panel
    headlight_power: float = 1.0  # the MuJoCo headlight, added to the ambient light

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("colour_to_ir",):
                continue
            if not value >= 0 or (value == 0 and f.name not in ("ir_shot_noise", "ir_read_noise",
                                                                 "pattern_seed")):
                raise ValueError(f"RaytraceConfig.{f.name} must be positive, got {value!r}")
        if self.window_px % 2 == 0 or self.window_px < 5:
            raise ValueError(f"RaytraceConfig.window_px must be odd and at least 5, got {self.window_px}")
