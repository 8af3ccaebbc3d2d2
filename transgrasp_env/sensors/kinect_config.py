"""Parameters of the Kinect v1 depth model, with defaults from the sensor literature.

Sources: Khoshelham & Elberink 2012 (range, random error), the Kinect's 7.5 cm
projector–camera baseline and ≈580 px IR focal length, 1/8-px disparity steps. Glass,
absorber and specular responses follow ClearGrasp's and Lysenkov's observations: glass
gives mostly no reading, or the depth of what lies behind it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

SENSOR_MODELS = ("fast", "raytraced")


@dataclass(frozen=True)
class KinectConfig:
    """Every knob of the depth model; `ideal=True` switches every effect off.

    `model` picks how depth is made: "fast" (these rules, on MuJoCo's renders) or
    "raytraced" (Mitsuba traces the projector's dots and the IR camera's view; block
    matching makes the depth; see `transgrasp_env.sensors.raytrace`). The ray-traced
    sensor uses the geometry (range, baseline) and the colour noise from here.
    """

    ideal: bool = False
    model: str = "fast"
    # 1. range (m)
    min_range: float = 0.5
    max_range: float = 4.0
    # 2. disparity: Z = f·b / d, d noisy and quantised
    baseline: float = 0.075  # m, IR projector to IR camera, along the optical +x axis
    ir_focal_px: float = 580.0  # at 640x480, whatever size the frames are rendered at
    disparity_step_px: float = 1.0 / 8.0
    disparity_noise_px: float = 0.1  # σ; gives ≈2.5 mm at 1 m, ≈4 cm at 4 m
    # 3. projector shadow
    projector_shadow: bool = True
    shadow_tolerance_px: float = 0.3
    # 4. edge dropout at depth discontinuities
    edge_jump: float = 0.03  # relative depth jump (ΔZ / Z) that counts as an edge
    edge_width_px: int = 2
    edge_dropout: float = 0.3  # share of the band's readings lost (much more leaves the
    # table too few valid readings between the objects of a cluttered view)
    # 5. material response, by optical class
    glass_hole: float = 0.8  # no-reading probability at normal incidence ...
    glass_hole_grazing: float = 1.0  # ... rising to this at grazing incidence
    glass_hole_thin: float = 0.95  # no-reading probability floor for walls ≤ thin_wall
    thin_wall: float = 0.0012  # m
    glass_behind_noise: float = 0.01  # m, σ of readings of the surface behind the glass
    absorber_hole: float = 0.97
    specular_mirror_deg: float = 50.0  # no reading where the surface normal is within this
    # angle of the viewing ray: there the projector (beside the camera) mirrors into it
    # (glossy metal, not a perfect mirror: the lobe is wide)
    specular_hole_elsewhere: float = 0.3
    diffuse_dropout: float = 0.002
    blob_px: int = 8  # size of correlated hole blobs
    # Pixel sizes (edge_width_px, blob_px) are VGA pixels, scaled to
    # the rendered resolution.
    # RGB
    rgb_noise: float = 2.0  # σ of additive sensor noise, grey levels
    glass_highlight_gain: float = 60.0  # lamp radiance over the scene's diffuse white
    glass_highlight_exponent: float = 200.0  # sharpness of a lamp's mirror image
    glass_index: float = 1.5  # refractive index, for Fresnel reflectance

    def __post_init__(self) -> None:
        if self.model not in SENSOR_MODELS:
            raise ValueError(f"KinectConfig.model must be one of {', '.join(SENSOR_MODELS)}, "
                             f"got {self.model!r}")
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, (bool, str)):
                continue
            if not value > 0 and f.name not in ("diffuse_dropout", "specular_hole_elsewhere",
                                                "rgb_noise", "edge_dropout"):
                raise ValueError(f"KinectConfig.{f.name} must be positive, got {value!r}")
            if value < 0:
                raise ValueError(f"KinectConfig.{f.name} must not be negative, got {value!r}")
        if self.min_range >= self.max_range:
            raise ValueError(f"KinectConfig range must have min_range < max_range, got "
                             f"{self.min_range} >= {self.max_range}")
        for name in ("glass_hole", "glass_hole_grazing", "glass_hole_thin", "absorber_hole",
                     "specular_hole_elsewhere", "diffuse_dropout", "edge_dropout"):
            if getattr(self, name) > 1:
                raise ValueError(f"KinectConfig.{name} is a probability, got {getattr(self, name)}")

    def depth_step(self, depth: float) -> float:
        """Depth quantisation step at `depth` (m): Z² · step / (f·b)."""
        return depth ** 2 * self.disparity_step_px / (self.ir_focal_px * self.baseline)
