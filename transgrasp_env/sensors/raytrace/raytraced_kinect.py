"""The Kinect v1 simulated from the light up: Mitsuba traces the projector's dots and the
IR camera's view through the scene (`InfraredCamera`), block matching turns the IR image
into depth (`depth_from_ir`), the depth is registered to the colour camera
(`register_depth`), and Mitsuba path-traces the colour image under the scene's lamps."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import mujoco
import numpy as np

from transgrasp_env.scene import Scene
from transgrasp_env.sensors.raytrace.infrared_camera import InfraredCamera, TracedView
from transgrasp_env.sensors.raytrace.mitsuba_scene import MitsubaScene
from transgrasp_env.sensors.raytrace.mitsuba_setup import VARIANT, mitsuba
from transgrasp_env.sensors.raytrace.raytrace_config import RaytraceConfig
from transgrasp_env.sensors.raytrace.registration import register_depth
from transgrasp_env.sensors.raytrace.stereo_matching import depth_from_ir


def _look_at(mi, world_from_camera: np.ndarray):
    """Mitsuba's camera transform for an optical-frame pose (x right, y down, z ahead)."""
    origin = world_from_camera[:3, 3]
    return mi.ScalarTransform4f().look_at(origin=origin.tolist(),
                                          target=(origin + world_from_camera[:3, 2]).tolist(),
                                          up=(-world_from_camera[:3, 1]).tolist())


def _disk(mi, position: np.ndarray, direction: np.ndarray, radius: float,
          radiance: list[float]) -> dict:
    """A disk area emitter of `radius` at `position`, facing `direction`."""
    up = [0.0, 0.0, 1.0] if abs(direction[2]) < 0.99 else [1.0, 0.0, 0.0]
    return {"type": "disk", "emitter": {"type": "area", "radiance": {"type": "rgb",
                                                                     "value": radiance}},
            "to_world": mi.ScalarTransform4f().look_at(
                origin=position.tolist(), target=(position + direction).tolist(),
                up=up).scale([radius, radius, 1.0])}


def _emitters(mi, model: mujoco.MjModel, data: mujoco.MjData, config: RaytraceConfig) -> dict:
    """The scene's lights for the colour camera. MuJoCo's lights cast no shadow through
    glass in a path tracer if they are deltas (a point or direction can never be hit
    through a refracting surface), so each becomes a lamp with a size: spot lamps disks of
    `lamp_radius`, directional lights a ceiling panel of `ceiling_radius` as bright on the
    table below it, and the headlight (a fill light from the camera, shadowless in
    MuJoCo) joins the ambient light, a constant environment."""
    ambient = model.vis.headlight.ambient + config.headlight_power * model.vis.headlight.diffuse
    emitters: dict = {"ambient": {"type": "constant", "radiance": {
        "type": "rgb", "value": ambient.tolist()}}}
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
    table_z = float(data.geom_xpos[table][2]) if table >= 0 else 0.0
    for light in np.flatnonzero(model.light_active):
        diffuse = model.light_diffuse[light].tolist()
        position, direction = data.light_xpos[light], data.light_xdir[light]
        if model.light_type[light] == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL:
            # irradiance π·diffuse on the table below: E = π L R² / (R² + H²)
            radius = config.ceiling_radius
            height = max(float(position[2]) - table_z, radius)
            scale = (radius ** 2 + height ** 2) / radius ** 2
            emitters[f"light{light}"] = _disk(mi, position, direction, radius,
                                              [d * scale for d in diffuse])
        elif model.light_type[light] == mujoco.mjtLightType.mjLIGHT_SPOT:
            # as bright on its axis as the spot (intensity = radiance · π r²); glass mirrors
            # it as a highlight
            radius = config.lamp_radius
            emitters[f"light{light}"] = _disk(
                mi, position, direction, radius,
                [config.lamp_power * d / (np.pi * radius ** 2) for d in diffuse])
    return emitters


class RaytracedKinect:
    """The ray-traced sensor of one scene; `capture` gives colour, depth and the IR image."""

    def __init__(self, scene: Scene, data: mujoco.MjData, K: np.ndarray, width: int,
                 height: int, baseline: float, near: float, far: float,
                 config: RaytraceConfig | None = None) -> None:
        self.config = config or RaytraceConfig()
        self.variant = VARIANT
        self.mi = mitsuba()
        self.K, self.width, self.height = K, width, height
        self.near, self.far, self.baseline = near, far, baseline
        self.ir_camera = InfraredCamera(K, width, height, baseline, near, self.config)
        self._reference: np.ndarray | None = None
        self.set_scene(scene, data)

    def set_scene(self, scene: Scene, data: mujoco.MjData) -> None:
        """Builds the Mitsuba scenes of `scene` (its lamps as `data` has them)."""
        mi, model = self.mi, scene.model
        fov = float(np.degrees(2 * np.arctan(self.height / 2 / self.K[1, 1])))
        camera = {"type": "perspective", "fov": fov, "fov_axis": "y",
                  "film": {"type": "hdrfilm", "width": self.width, "height": self.height,
                           "rfilter": {"type": "box"}, "pixel_format": "rgb"},
                  "sampler": {"type": "multijitter", "sample_count": self.config.colour_samples}}
        extra = {"integrator": {"type": "path", "max_depth": self.config.colour_max_depth},
                 "colour_camera": camera,
                 **_emitters(mi, model, data, self.config)}
        self._ir = MitsubaScene(mi, scene, infrared=True)
        self._colour = MitsubaScene(mi, scene, infrared=False, extra=extra)

    def reference(self) -> np.ndarray:
        """The IR image of the pattern on the reference wall (made once)."""
        if self._reference is None:
            self._reference = self.ir_camera.reference(self.mi)
        return self._reference

    def capture(self, data: mujoco.MjData, world_from_camera: np.ndarray,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rgb uint8, depth float32 m registered to the colour camera, IR uint8) of `data`.

        Every Mitsuba (Dr.Jit) call runs on this thread: the IR view is traced first, then the
        colour image renders here while a helper thread gathers the dots and matches (numpy
        and OpenCV alone). Dr.Jit's kernels are launched asynchronously per thread, so
        sharing its arrays across threads can race. The random numbers are drawn in the same
        order as one after the other."""
        mi, config = self.mi, self.config
        colour_from_ir = np.eye(4)
        colour_from_ir[0, 3] = config.colour_to_ir
        world_from_ir = world_from_camera @ colour_from_ir
        reference = self.reference()
        self._ir.update(data)
        traced = self.ir_camera.trace(mi, self._ir.scene, world_from_ir, rng)
        noise = self.ir_camera.noise(rng)
        colour_seed = int(rng.integers(2**31))
        self._colour.update(data)
        params = self._colour.params
        params["colour_camera.to_world"] = mi.Transform4f(_look_at(mi, world_from_camera).matrix)
        params.update()
        with ThreadPoolExecutor(1) as pool:
            matched = pool.submit(self._match, traced, noise, reference, colour_from_ir)
            rgb = self._render_colour(colour_seed)
            ir, depth = matched.result()
        return rgb, depth, ir

    def _match(self, traced: TracedView, noise: np.ndarray, reference: np.ndarray,
               colour_from_ir: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The IR image of a traced view and its depth registered to the colour camera
        (numpy and OpenCV: no Mitsuba call, so it runs beside a render)."""
        config = self.config
        ir = self.ir_camera.exposed(self.ir_camera.gather(traced), noise)
        depth_ir = depth_from_ir(ir, reference, float(self.K[0, 0]), self.baseline,
                                 config.reference_distance, self.near, self.far,
                                 config.window_px, config.min_score, config.uniqueness)
        depth = register_depth(depth_ir, self.K, self.K, colour_from_ir,
                               (self.height, self.width))
        return ir, depth

    def _render_colour(self, seed: int) -> np.ndarray:
        image = self.mi.render(self._colour.scene, seed=seed, spp=self.config.colour_samples)
        return np.clip(np.asarray(image.numpy())[..., :3] * 255.0, 0, 255).round().astype(np.uint8)
