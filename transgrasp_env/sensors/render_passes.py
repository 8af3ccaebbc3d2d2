"""The two offscreen renders a Kinect frame needs, read back as numpy arrays.

Pass 1 (lit) gives the colour image and, because MuJoCo draws transparent geoms without
writing depth, the depth of whatever lies *behind* the glass. Pass 2 (segmentation)
draws every geom in a flat id colour with depth, giving geom ids and the true first-surface
depth, glass included.

Each pass has its own GL context on its own thread, so the two renders (and the decoding
of each into metres and ids) run at the same time (a software renderer leaves a core idle
during much of one pass: ≈ 25 % less wall time on two cores). The skybox is left out of
the lit pass whenever the camera's whole view ends on the floor (as the head Kinect's does
when it looks at a table): the picture is the same and the pass 10-20 % cheaper. Geoms
whose bounding sphere lies wholly outside the camera's view (the PR2's base, its far arm,
the head around the camera) are left out of both passes: without shadows or reflections
they cannot touch a pixel, and a software renderer pays for every vertex it is handed.
Both are switches of `PassRenderer` (`skip_hidden_sky`, `cull_out_of_view`, on by
default). Textures are filtered trilinearly, not anisotropically (see
`_filter_textures_isotropically`).
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable

import cv2
import mujoco
import numpy as np

from transgrasp_env.camera import camera_intrinsics
from transgrasp_env.errors import RenderingError
from transgrasp_env.render_fork_guard import check_can_render

SKY_HIDDEN_WITHIN = 20.0  # m: the floor is drawn well beyond this (sky first shows past ~60 m)


@dataclass(frozen=True)
class RenderedPasses:
    """Raw renderer output for one camera (rows top to bottom)."""

    rgb: np.ndarray  # (H, W, 3) uint8, lit, glass blended
    depth: np.ndarray  # (H, W) float32 m, first surface incl. glass; NaN where nothing
    depth_behind_glass: np.ndarray  # (H, W) float32 m, first non-transparent surface, or NaN
    geom_ids: np.ndarray  # (H, W) int32, −1 where nothing
    read_ids: Any = None  # what the `read_ids` handed to `render` made of the geom ids


class _Pass:
    """One render of the camera into its own GL context; used only by the thread that made it."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int,
                 segmentation: bool) -> None:
        from mujoco import gl_context  # imported late: the GL backend is chosen at import

        check_can_render()

        self._model = model
        self._gl = gl_context.GLContext(width, height)
        self._gl.make_current()
        # made with the model's multisampling off (`PassRenderer`): exact depth edges
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        _filter_textures_isotropically(self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=4 * model.ngeom + 100)
        flags = self._scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = (
            segmentation)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._segmentation = segmentation
        self.colour = np.empty((height, width, 3), np.uint8)  # rows bottom to top, as GL reads
        self.window_depth = np.empty((height, width), np.float32)
        extent = model.stat.extent
        near, far = model.vis.map.znear * extent, model.vis.map.zfar * extent
        # reverse-Z window depth -> metres: Z = d / (z + c), the mapping mujoco.Renderer uses
        self._c = np.float32(0.5 * (far + near) / (far - near) - 0.5)
        self._d = np.float32(far * near / (far - near))

    def upload_texture(self, texture: int) -> None:
        """Sends the model's texels of `texture` to this pass's context again."""
        self._gl.make_current()
        mujoco.mjr_uploadTexture(self._model, self._context, texture)

    def render(self, data: mujoco.MjData, skybox: bool = True,
               hidden_geoms: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The view of `data`, leaving out the model geoms flagged in `hidden_geoms`, decoded
        (rows top to bottom): lit, (rgb, depth behind glass); segmentation, (depth, geom ids).
        """
        self._gl.make_current()
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = skybox
        if hidden_geoms is not None:
            for geom in self._scene.geoms[:self._scene.ngeom]:
                if geom.objtype == mujoco.mjtObj.mjOBJ_GEOM and hidden_geoms[geom.objid]:
                    geom.type = mujoco.mjtGeom.mjGEOM_NONE  # mjr_render draws nothing for it
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self.colour, self.window_depth, self._rect, self._context)
        depth = _metres(self.window_depth, self._c, self._d)
        if not self._segmentation:
            return np.flipud(self.colour).copy(), depth
        return depth, _geom_ids(self.colour, self.geom_of_segment())

    def geom_of_segment(self) -> np.ndarray:
        """Lookup from segmentation colour (segid + 1, 0 = nothing) to geom id, −1 if none."""
        lut = np.full(self._scene.ngeom + 1, -1, np.int32)
        for i in range(self._scene.ngeom):
            geom = self._scene.geoms[i]
            if geom.segid >= 0 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lut[geom.segid + 1] = geom.objid
        return lut

    def close(self) -> None:
        self._gl.make_current()
        self._context.free()
        self._gl.free()


def _filter_textures_isotropically(context: mujoco.MjrContext) -> None:
    """Plain trilinear filtering for the context's 2D textures, not mujoco's anisotropic one.

    On a software renderer anisotropic filtering costs ≈ 30 % of the lit pass (the floor and
    table are seen at grazing angles); the textures far across the table come out softer,
    as through the Kinect's own colour optics.
    """
    from OpenGL import GL  # PyOpenGL: mujoco's own EGL and OSMesa backends use it
    from OpenGL.error import GLError

    texture_max_anisotropy = 0x84FE  # GL 4.6 / EXT_texture_filter_anisotropic
    try:
        for name, kind in zip(context.texture[:context.ntexture],
                              context.textureType[:context.ntexture]):
            if kind == mujoco.mjtTexture.mjTEXTURE_2D:
                GL.glBindTexture(GL.GL_TEXTURE_2D, int(name))
                GL.glTexParameterf(GL.GL_TEXTURE_2D, texture_max_anisotropy, 1.0)
    except GLError:  # a GL without anisotropic filtering: nothing to switch off
        pass
    finally:
        GL.glBindTexture(GL.GL_TEXTURE_2D, 0)


class _InlineExecutor(Executor):
    """Runs each call at once in the caller's thread (for GLFW, whose contexts stay there)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:  # handed to the caller through the future
            future.set_exception(error)
        return future


class PassRenderer:
    """Offscreen renderer for one camera at one resolution; create lazily, `close()` when done."""

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int,
                 cull_out_of_view: bool = True, skip_hidden_sky: bool = True) -> None:
        """`cull_out_of_view`: leave out of both passes the geoms `geoms_out_of_view` names;
        `skip_hidden_sky`: leave the skybox out of the lit pass where `sky_in_view` is False.
        Neither changes a picture; both make it cheaper on a software renderer."""
        from mujoco import gl_context  # imported late: the GL backend is chosen at import

        check_can_render()

        windowed = gl_context.GLContext.__module__.endswith("glfw")
        if windowed and not os.environ.get("DISPLAY"):
            raise RenderingError(
                "mujoco chose its GLFW (windowed) backend and there is no display: mujoco was "
                "imported before transgrasp_env with MUJOCO_GL unset. Import transgrasp_env "
                "first, or set MUJOCO_GL=egl (or osmesa) before starting Python.")

        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > buffer[0] or height > buffer[1]:
            raise ValueError(f"{width}x{height} exceeds the model's offscreen buffer "
                             f"{buffer[0]}x{buffer[1]} (<visual><global offwidth/offheight>)")
        self._width, self._height = width, height
        self.cull_out_of_view, self.skip_hidden_sky = bool(cull_out_of_view), bool(skip_hidden_sky)
        self._threads: list[Executor] = [
            _InlineExecutor() if windowed else
            ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"transgrasp-{name}-pass")
            for name in ("lit", "segmentation")]
        samples = model.vis.quality.offsamples
        model.vis.quality.offsamples = 0  # no multisampling: exact depth edges, 2.5x faster
        try:  # both contexts at once, each on its pass's thread
            made = [thread.submit(_Pass, model, camera_id, width, height, segmentation)
                    for thread, segmentation in zip(self._threads, (False, True))]
            self._lit, self._segmentation = (future.result() for future in made)
        finally:
            model.vis.quality.offsamples = samples
        self._camera_id = camera_id
        self._floor = _floor_half_extent(model)
        half_height = np.tan(np.deg2rad(model.cam_fovy[camera_id]) / 2)
        self._corner_rays = np.array([[sx * half_height * width / height, sy * half_height, -1.0]
                                      for sx in (-1, 1) for sy in (-1, 1)])
        self._view_planes = view_planes(camera_intrinsics(model, camera_id, width, height),
                                         width, height)
        # planes (radius 0) are never left out; the margin covers float32 vertices
        self._cull_radius = np.where(model.geom_rbound > 0, model.geom_rbound + 1e-3, np.inf)

    def geoms_out_of_view(self, data: mujoco.MjData) -> np.ndarray:
        """(ngeom,) bool: geoms whose bounding sphere lies wholly outside the view frustum."""
        rotation = data.cam_xmat[self._camera_id].reshape(3, 3)
        in_camera = (data.geom_xpos - data.cam_xpos[self._camera_id]) @ rotation
        return np.any(in_camera @ self._view_planes.T > self._cull_radius[:, None], axis=1)

    def sky_in_view(self, data: mujoco.MjData) -> bool:
        """False when every corner ray of the view meets the floor (z = 0) within
        SKY_HIDDEN_WITHIN: the view is then floor and what stands on it, the sky hidden."""
        if self._floor is None:
            return True
        origin = data.cam_xpos[self._camera_id]
        if origin[2] <= 0:
            return True
        rays = self._corner_rays @ data.cam_xmat[self._camera_id].reshape(3, 3).T
        if np.any(rays[:, 2] >= 0):  # a corner looks level or up
            return True
        reach = origin[2] / -rays[:, 2]  # ray parameter of the floor hit
        hits = origin[:2] + reach[:, None] * rays[:, :2]
        return bool(np.any(reach * np.linalg.norm(rays, axis=1) > SKY_HIDDEN_WITHIN)
                    or np.any(np.abs(hits) > self._floor))

    def render(self, data: mujoco.MjData,
               read_ids: Callable[[np.ndarray], Any] | None = None) -> RenderedPasses:
        """Both passes of `data`'s view; `read_ids(geom_ids)`, if given, runs on the
        segmentation pass's thread as soon as the ids are decoded (while the lit pass may
        still be drawing), its result in `RenderedPasses.read_ids`."""
        if not self._threads:
            raise RenderingError("this renderer was closed")
        hidden = self.geoms_out_of_view(data) if self.cull_out_of_view else None
        skybox = self.sky_in_view(data) if self.skip_hidden_sky else True
        lit = self._threads[0].submit(self._lit.render, data, skybox, hidden)
        segmentation = self._threads[1].submit(self._segmentation_and_ids, data, hidden, read_ids)
        rgb, behind = lit.result()
        depth, geom_ids, read = segmentation.result()
        return RenderedPasses(rgb=rgb, depth=depth, depth_behind_glass=behind, geom_ids=geom_ids,
                              read_ids=read)

    def _segmentation_and_ids(self, data: mujoco.MjData, hidden: np.ndarray | None,
                              read_ids: Callable[[np.ndarray], Any] | None):
        depth, geom_ids = self._segmentation.render(data, True, hidden)
        return depth, geom_ids, None if read_ids is None else read_ids(geom_ids)

    def upload_texture(self, texture: int) -> None:
        """Re-uploads `texture` to the lit pass (the segmentation pass draws no textures)."""
        self._threads[0].submit(self._lit.upload_texture, texture).result()

    def close(self) -> None:
        for thread, render_pass in zip(self._threads, (self._lit, self._segmentation)):
            thread.submit(render_pass.close).result()
            thread.shutdown()
        self._threads = []


def view_planes(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """(5, 3) outward unit normals of the planes bounding the view, in MuJoCo's camera frame
    (x right, y up, looking down −z): four sides through the pixel grid's outer edges, and
    the image plane (nothing behind the camera is seen)."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    left, right = (cx + 0.5) / fx, (width - 0.5 - cx) / fx  # tangents of the half-angles
    top, bottom = (cy + 0.5) / fy, (height - 0.5 - cy) / fy  # (image rows run down, y up)
    planes = np.array([[1.0, 0.0, right], [-1.0, 0.0, left], [0.0, 1.0, top],
                       [0.0, -1.0, bottom], [0.0, 0.0, 1.0]])
    return planes / np.linalg.norm(planes, axis=1, keepdims=True)


def _floor_half_extent(model: mujoco.MjModel) -> np.ndarray | None:
    """(2,) half sizes of the world's visible, upward-facing plane at z = 0 centred on the
    origin (scene.xml's floor; inf for an infinite plane), or None if there is none."""
    for geom in range(model.ngeom):
        if (model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_PLANE and model.geom_bodyid[geom] == 0
                and np.allclose(model.geom_pos[geom], 0) and model.geom_rgba[geom, 3] > 0
                and np.allclose(model.geom_quat[geom], [1, 0, 0, 0])):
            size = model.geom_size[geom, :2]
            return np.where(size > 0, size, np.inf)
    return None



def _metres(window_depth: np.ndarray, c: np.float32, d: np.float32) -> np.ndarray:
    """Window depths (float32) to metres, d / (z + c), NaN at the far plane (z = 0); rows
    flipped to run top to bottom."""
    z = np.flipud(window_depth)
    with np.errstate(divide="ignore"):
        depth = d / (z + c)
    depth[~(z > 0)] = np.nan
    return depth


def _geom_ids(id_colours: np.ndarray, lut: np.ndarray) -> np.ndarray:
    """Segmentation colours (H, W, 3) uint8 to geom ids (−1: nothing) through `lut`
    (colour r | g << 8 | b << 16 = segid + 1, beyond the table: its last entry); rows
    flipped to run top to bottom."""
    height, width = id_colours.shape[:2]
    # RGBA (alpha 255) read as little-endian uint32 is r | g << 8 | b << 16 | 255 << 24
    segid = cv2.cvtColor(id_colours, cv2.COLOR_RGB2RGBA).view("<u4").reshape(height, width)
    segid &= 0xFFFFFF
    np.minimum(segid, len(lut) - 1, out=segid)
    return lut.take(segid[::-1].astype(np.intp))
