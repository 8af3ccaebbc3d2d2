"""The head Kinect: renders a frame and passes it through the Kinect v1 sensor model."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import mujoco
import numpy as np

from transgrasp_env.camera import camera_intrinsics, camera_pose_optical
from transgrasp_env.objects import OPTICAL_CLASSES
from transgrasp_env.poses import body_pose
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.scene import Scene
from transgrasp_env.sensors.depth_model import (GLASS, NO_SURFACE, SPECULAR, SurfaceInputs,
                                                apply_depth_model, geometric_masks)
from transgrasp_env.sensors.frame import GroundTruth, KinectFrame
from transgrasp_env.sensors.glass_appearance import reflect_glass_pixels
from transgrasp_env.sensors.kernels import add_sensor_noise, incidence_cosine, surface_normals
from transgrasp_env.sensors.kinect_config import KinectConfig
from transgrasp_env.sensors.raytrace import VARIANT, RaytracedKinect, mitsuba
from transgrasp_env.sensors.render_passes import PassRenderer
from transgrasp_env.sensors.noise_fields import NORMAL_QUANTILES, normal_draws


class KinectSensor:
    """An RGB-D sensor on one camera of a scene (the PR2's head Kinect by default).

    The renderer is made on the first `capture` (an EGL context must not exist before a
    fork) and freed by `close()`; the sensor is also a context manager. The projector
    shadow, the edge band and the colour image (glass reflections, noise) are computed on a
    thread of the sensor's own while the depth model draws its material response; colour and
    depth have their own random streams (the depth stream is seeded by a draw from the
    generator handed in), so frames stay a function of the seed.
    """

    def __init__(self, scene: Scene, width: int = 640, height: int = 480,
                 config: KinectConfig | None = None, camera: str = HEAD_CAMERA,
                 model: str | None = None) -> None:
        """`model` ("fast" or "raytraced"), if given, overrides `config.model`."""
        for name, value in (("width", width), ("height", height)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value <= 0:
                raise ValueError(f"Kinect {name} must be a positive integer, got {value!r}")
        self.scene = scene
        self.config = config or KinectConfig()
        if model is not None:
            self.config = replace(self.config, model=model)
        if self.config.model == "raytraced":
            mitsuba()  # a missing extra or libLLVM is named now, not at the first capture
        self._raytraced: RaytracedKinect | None = None
        self._raytraced_stale = False
        self.camera = camera
        self.width, self.height = int(width), int(height)
        self.K = camera_intrinsics(scene.model, camera, self.width, self.height)
        self._camera_id = scene.model.camera(camera).id
        self._renderer: PassRenderer | None = None
        self._worker: ThreadPoolExecutor | None = None
        self._rgb_noise_table: tuple[float, np.ndarray] = (np.nan, np.empty(0, np.int16))
        # of the latest capture: both renders with the ids read off (ground truth), and the
        # sensor model (depth model, colour image) after them
        self.last_timing = {"render_s": 0.0, "model_s": 0.0}
        self._read_scene(scene)

    def _read_scene(self, scene: Scene) -> None:
        codes = [OPTICAL_CLASSES.index(c) for c in scene.geom_optical_class]
        self._class_of_geom = np.array(codes + [NO_SURFACE], np.uint8)  # index −1: nothing
        self._object_of_geom = np.append(scene.geom_object, -1).astype(np.int16)
        self._shiny_geom = np.isin(self._class_of_geom, (GLASS, SPECULAR))
        thin = [o.definition.profile.hollow and (o.definition.profile.wall or 1.0)
                <= self.config.thin_wall for o in scene.objects]
        self._thin_object = np.array(thin + [False], bool)

    def set_scene(self, scene: Scene, texture: int | None = None) -> None:
        """Another scene written into the same model (a `ScenePool`'s): the renderer stays;
        `texture`, if given, is re-uploaded to it (its texels changed)."""
        if scene.model is not self.scene.model:
            raise ValueError("set_scene takes a scene of the sensor's own model; make a new "
                             "KinectSensor for another model")
        self.scene = scene
        self._read_scene(scene)
        self._raytraced_stale = True  # its Mitsuba scenes are made anew at the next capture
        if texture is not None and self._renderer is not None:
            self._renderer.upload_texture(texture)

    def capture(self, data: mujoco.MjData, rng: np.random.Generator) -> KinectFrame:
        """One frame of the scene as `data` has it (after mj_forward or mj_step)."""
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        if self._renderer is None:
            self._renderer = PassRenderer(self.scene.model, self._camera_id, self.width,
                                          self.height)
            self._worker = ThreadPoolExecutor(
                max_workers=1, thread_name_prefix="transgrasp-sensor-model")
        start = time.perf_counter()
        # the ground truth's per-pixel objects and optical classes are read off the geom ids
        # on the segmentation pass's thread, while the lit pass finishes
        passes = self._renderer.render(data, self._read_ids)
        rendered = time.perf_counter()
        optical, object_ids, shiny = passes.read_ids
        vga_scale, fx = self.width / 640, float(self.K[0, 0])
        if not self.config.ideal and self.config.model == "fast":  # first the work that
            # needs only the rendered depths
            masks = self._worker.submit(geometric_masks, passes.depth,
                                        passes.depth_behind_glass, fx, self.config, vga_scale)
        world_from_camera = camera_pose_optical(self.scene.model, data, self._camera_id)

        rgb, depth, ir = passes.rgb, passes.depth, None
        if self.config.model == "raytraced":
            rgb, depth, ir = self._raytrace(data, world_from_camera, rng)
        elif not self.config.ideal:
            rows = shiny // self.width
            cols = shiny - rows * self.width  # (np.divmod is several times slower)
            points, normals = surface_normals(passes.depth, self.K, rows, cols)
            glass = optical.ravel()[shiny] == GLASS
            depth_rng = np.random.default_rng(rng.integers(2**63))  # before the colour thread
            # beside the material response: the colour image (the masks are under way)
            colour = self._worker.submit(self._colour_image, rgb, shiny, np.flatnonzero(glass),
                                         points, normals, data, world_from_camera, rng)
            inputs = SurfaceInputs(
                depth=passes.depth, depth_behind_glass=passes.depth_behind_glass,
                optical_class=optical, shiny_rows=rows, shiny_cols=cols,
                shiny_cos=incidence_cosine(points, normals),
                shiny_thin=self._thin_object[object_ids.ravel()[shiny]] & glass,
                fx=fx, vga_scale=vga_scale)
            depth = apply_depth_model(inputs, self.config, depth_rng, masks)
            rgb = colour.result()

        objects = tuple(o.moved_to(body_pose(data, o.name)) for o in self.scene.objects)
        truth = GroundTruth(object_ids=object_ids, geom_ids=passes.geom_ids,
                            optical_class=optical, ideal_depth=passes.depth,
                            depth_behind_glass=passes.depth_behind_glass, objects=objects)
        self.last_timing = {"render_s": rendered - start,
                            "model_s": time.perf_counter() - rendered}
        return KinectFrame(rgb=rgb, depth=depth, K=self.K.copy(),
                           world_from_camera=world_from_camera, ground_truth=truth, ir=ir)

    @property
    def variant(self) -> str:
        """How frames are made: "fast", or the Mitsuba variant that ray-traces them."""
        return VARIANT if self.config.model == "raytraced" else "fast"

    def _raytrace(self, data: mujoco.MjData, world_from_camera: np.ndarray,
                  rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Colour, depth and IR image from the ray-traced sensor, colour noise added."""
        if self._raytraced is None:
            config = self.config
            self._raytraced = RaytracedKinect(self.scene, data, self.K, self.width, self.height,
                                              config.baseline, config.min_range,
                                              config.max_range)
        elif self._raytraced_stale:  # another scene in the same model (the reference stays)
            self._raytraced.set_scene(self.scene, data)
        self._raytraced_stale = False
        rgb, depth, ir = self._raytraced.capture(data, world_from_camera, rng)
        if self.config.rgb_noise > 0:
            rgb = self._with_sensor_noise(rgb, rng)
        return rgb, depth, ir

    def _read_ids(self, geom_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per pixel optical class and object index, and the flat indices of shiny pixels."""
        geom = geom_ids.astype(np.intp)  # −1 (nothing): the tables' last entry
        return (self._class_of_geom.take(geom), self._object_of_geom.take(geom),
                np.flatnonzero(self._shiny_geom.take(geom)))

    def _colour_image(self, rgb: np.ndarray, pixels: np.ndarray, glass: np.ndarray,
                      points: np.ndarray, normals: np.ndarray, data: mujoco.MjData,
                      world_from_camera: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The Kinect's colour image: glass reflections, then sensor noise from `rng`."""
        rgb = self._with_glass_reflections(rgb, pixels, glass, points, normals, data,
                                           world_from_camera)
        return self._with_sensor_noise(rgb, rng) if self.config.rgb_noise > 0 else rgb

    def _with_glass_reflections(self, rgb: np.ndarray, pixels: np.ndarray, glass: np.ndarray,
                                points: np.ndarray, normals: np.ndarray, data: mujoco.MjData,
                                world_from_camera: np.ndarray) -> np.ndarray:
        """rgb with Fresnel reflections at the pixels `pixels[glass]` (flat indices)."""
        if len(glass) == 0:
            return rgb
        model = self.scene.model
        active = np.flatnonzero(model.light_active)
        rotation, origin = world_from_camera[:3, :3], world_from_camera[:3, 3]
        lamps = ((data.light_xpos[active] - origin) @ rotation).astype(np.float32)
        out = rgb.copy()
        reflect_glass_pixels(out.reshape(-1, 3), pixels, points, normals, glass, lamps,
                             model.light_specular[active].astype(np.float32),
                             rotation[2].astype(np.float32), self.config)
        return out

    def _with_sensor_noise(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Additive noise, correlated over 2×2 pixels like a demosaiced Bayer sensor's."""
        height, width = rgb.shape[:2]
        draws = normal_draws(rng, ((height + 1) // 2) * ((width + 1) // 2) * 3)
        sigma = float(self.config.rgb_noise)
        if self._rgb_noise_table[0] != sigma:  # grey levels added per 16-bit draw
            levels = np.rint(NORMAL_QUANTILES * np.float32(sigma))
            self._rgb_noise_table = (sigma, np.clip(levels, -255, 255).astype(np.int16))
        return add_sensor_noise(rgb, draws, self._rgb_noise_table[1])

    def close(self) -> None:
        """Frees the renderer; the sensor can capture again afterwards (a new one is made)."""
        self._raytraced = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
            self._worker.shutdown()
            self._worker = None

    def __enter__(self) -> "KinectSensor":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

