"""The two offscreen renders a Kinect frame needs, read back as numpy arrays.

Pass 1 (lit) gives the colour image and, because MuJoCo draws transparent geoms without
writing depth, the depth of whatever lies *behind* the glass. Pass 2 (segmentation)
draws every geom in a flat id colour with depth, giving geom ids and the true first-surface
depth, glass included. One scene update serves both.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np

from transgrasp_env.errors import RenderingError


@dataclass(frozen=True)
class RenderedPasses:
    """Raw renderer output for one camera (rows top to bottom)."""

    rgb: np.ndarray  # (H, W, 3) uint8, lit, glass blended
    depth: np.ndarray  # (H, W) float32 m, first surface incl. glass; NaN where nothing
    depth_behind_glass: np.ndarray  # (H, W) float32 m, first non-transparent surface, or NaN
    geom_ids: np.ndarray  # (H, W) int32, −1 where nothing


class PassRenderer:
    """Offscreen renderer for one camera at one resolution; create lazily, `close()` when done."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int) -> None:
        from mujoco import gl_context  # imported late: the GL backend is chosen at import

        if gl_context.GLContext.__module__.endswith("glfw") and not os.environ.get("DISPLAY"):
            raise RenderingError(
                "mujoco chose its GLFW (windowed) backend and there is no display: mujoco was "
                "imported before transgrasp_env with MUJOCO_GL unset. Import transgrasp_env "
                "first, or set MUJOCO_GL=egl (or osmesa) before starting Python.")

        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > buffer[0] or height > buffer[1]:
            raise ValueError(f"{width}x{height} exceeds the model's offscreen buffer "
                             f"{buffer[0]}x{buffer[1]} (<visual><global offwidth/offheight>)")
        self._model = model
        self._width, self._height = width, height
        self._gl = gl_context.GLContext(width, height)
        self._gl.make_current()
        samples = model.vis.quality.offsamples
        model.vis.quality.offsamples = 0  # no multisampling: exact depth edges, 2.5x faster
        try:
            self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        finally:
            model.vis.quality.offsamples = samples
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=4 * model.ngeom + 100)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._ids = np.empty((height, width, 3), np.uint8)
        self._z_lit = np.empty((height, width), np.float32)
        self._z_seg = np.empty((height, width), np.float32)
        extent = model.stat.extent
        near, far = model.vis.map.znear * extent, model.vis.map.zfar * extent
        # reverse-Z window depth -> metres: Z = d / (z + c), the mapping mujoco.Renderer uses
        self._c = np.float32(0.5 * (far + near) / (far - near) - 0.5)
        self._d = np.float32(far * near / (far - near))

    def _metric(self, z: np.ndarray) -> np.ndarray:
        window = np.flipud(z)
        metres = self._d / (window + self._c)
        metres[window <= 0] = np.nan  # the far plane: nothing there
        return metres

    def render(self, data: mujoco.MjData) -> RenderedPasses:
        self._gl.make_current()
        flags = self._scene.flags
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self._rgb, self._z_lit, self._rect, self._context)
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
        try:
            mujoco.mjr_render(self._rect, self._scene, self._context)
            mujoco.mjr_readPixels(self._ids, self._z_seg, self._rect, self._context)
        finally:
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
        lut = np.full(self._scene.ngeom + 1, -1, np.int32)
        for i in range(self._scene.ngeom):
            geom = self._scene.geoms[i]
            if geom.segid >= 0 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lut[geom.segid + 1] = geom.objid
        ids = np.flipud(self._ids).astype(np.int32)
        segid = ids[..., 0] | (ids[..., 1] << 8) | (ids[..., 2] << 16)
        return RenderedPasses(rgb=np.flipud(self._rgb).copy(), depth=self._metric(self._z_seg),
                              depth_behind_glass=self._metric(self._z_lit),
                              geom_ids=lut[np.minimum(segid, len(lut) - 1)])

    def close(self) -> None:
        if self._gl is not None:
            self._gl.make_current()
            self._context.free()
            self._gl.free()
            self._gl = None
