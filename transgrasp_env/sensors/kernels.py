"""The sensor model's compiled per-pixel kernels, each beside the plain numpy it must equal.

A kernel is compiled only where its numpy version costs clearly more of the frame time
(measured at 640x480 in the sensor pipeline, see benchmarks/kinect_speed.py). Every
`name` here has a `name_reference` with the same arguments and the same result, bit for
bit (same operations, same order, same dtypes); tests/test_sensor_kernels.py holds them to
it. `name` converts and allocates, `_name` is the compiled loop. Nothing else in the
sensors imports numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


# --- disparity quantisation (depth model step 2), every pixel of the frame ---------------

def disparity_readings(depth: np.ndarray, draws: np.ndarray, quantiles: np.ndarray,
                       noise_steps: np.float32, focal_baseline_steps: np.float32,
                       max_steps: int, readings: np.ndarray) -> np.ndarray:
    """(H, W) float32: per pixel k = ⌊f·b/(step·Z) + noise + ½⌋ clipped to [0, max_steps]
    (NaN depth: k = 0), the reading `readings[k]`; the noise is quantiles[draw] · noise_steps.

    depth (H, W) float32, draws (H·W,) uint16, quantiles (65536,) float32, readings
    (max_steps + 1,) float32.
    """
    depth = np.ascontiguousarray(depth, np.float32)
    out = np.empty(depth.shape, np.float32)
    _disparity_readings(depth.ravel(), draws, quantiles, np.float32(noise_steps),
                        np.float32(focal_baseline_steps), int(max_steps), readings, out.ravel())
    return out


def disparity_readings_reference(depth: np.ndarray, draws: np.ndarray, quantiles: np.ndarray,
                                 noise_steps: np.float32, focal_baseline_steps: np.float32,
                                 max_steps: int, readings: np.ndarray) -> np.ndarray:
    """`disparity_readings` in numpy."""
    depth = np.asarray(depth, np.float32)
    steps = quantiles[draws].reshape(depth.shape) * np.float32(noise_steps)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps += np.float32(focal_baseline_steps) / depth
    steps += np.float32(0.5)
    steps[~(steps > 0)] = 0  # NaN (no reading) -> 0 steps: no reading
    np.minimum(steps, np.float32(max_steps), out=steps)
    return readings[steps.astype(np.intp)]


@njit(cache=True, nogil=True, error_model="numpy")
def _disparity_readings(depth, draws, quantiles, noise_steps, focal_baseline_steps, max_steps,
                        readings, out):
    half = np.float32(0.5)
    top = np.float32(max_steps)
    for i in range(depth.size):
        steps = quantiles[draws[i]] * noise_steps + focal_baseline_steps / depth[i] + half
        if not steps > 0:  # NaN (no reading) -> 0 steps: no reading
            steps = np.float32(0)
        if steps > top:
            steps = top
        out[i] = readings[int(steps)]


# --- projector shadow (depth model step 3), every pixel of the frame ---------------------

def projector_shadow_rows(depth: np.ndarray, focal_baseline: np.float32,
                          tolerance: np.float32) -> np.ndarray:
    """(H, W) bool: with projector column p(u) = u − f·b/Z(u) (NaN depth: p = u), pixel u
    is in shadow where p(u) > min(p(u') for u' > u) + tolerance, row by row."""
    depth = np.ascontiguousarray(depth, np.float32)
    shadow = np.empty(depth.shape, np.bool_)
    _projector_shadow_rows(depth, np.float32(focal_baseline), np.float32(tolerance), shadow)
    return shadow


def projector_shadow_rows_reference(depth: np.ndarray, focal_baseline: np.float32,
                                    tolerance: np.float32) -> np.ndarray:
    """`projector_shadow_rows` in numpy: a running minimum from the right of each row."""
    depth = np.asarray(depth, np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.float32(focal_baseline) / depth
    projector_u = np.arange(depth.shape[1], dtype=np.float32) - np.where(
        shift > 0, shift, np.float32(0))  # NaN -> 0
    beyond = np.empty_like(projector_u)  # min projector column of the pixels right of u
    beyond[:, -1:] = np.inf
    beyond[:, :-1] = np.minimum.accumulate(projector_u[:, :0:-1], axis=1)[:, ::-1]
    return projector_u > beyond + np.float32(tolerance)


@njit(cache=True, nogil=True, error_model="numpy")
def _projector_shadow_rows(depth, focal_baseline, tolerance, shadow):
    height, width = depth.shape
    projector_u = np.empty(width, np.float32)
    for y in range(height):
        row = depth[y]
        for u in range(width):  # (vectorises: no dependence between columns)
            shift = focal_baseline / row[u]
            projector_u[u] = np.float32(u) - (shift if shift > 0 else np.float32(0))  # NaN -> 0
        beyond = np.float32(np.inf)  # min projector column of the pixels right of u
        for u in range(width - 1, -1, -1):
            shadow[y, u] = projector_u[u] > beyond + tolerance
            beyond = projector_u[u] if projector_u[u] < beyond else beyond


# --- colour sensor noise, every pixel and channel of the frame ----------------------------

def add_sensor_noise(rgb: np.ndarray, draws: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """(H, W, C) uint8: rgb + levels[draw], saturated, one draw per 2×2 block and channel
    (draws (⌈H/2⌉·⌈W/2⌉·C,) uint16, row-major over blocks, then channels; levels int16)."""
    return _add_sensor_noise(np.ascontiguousarray(rgb, np.uint8), draws, levels)


def add_sensor_noise_reference(rgb: np.ndarray, draws: np.ndarray, levels: np.ndarray
                               ) -> np.ndarray:
    """`add_sensor_noise` in numpy."""
    height, width, channels = rgb.shape
    blocks = levels[draws[:((height + 1) // 2) * ((width + 1) // 2) * channels]].reshape(
        (height + 1) // 2, (width + 1) // 2, channels)
    offsets = blocks.repeat(2, axis=0).repeat(2, axis=1)[:height, :width]
    return np.clip(rgb.astype(np.int16) + offsets, 0, 255).astype(np.uint8)


@njit(cache=True, nogil=True, error_model="numpy")
def _add_sensor_noise(rgb, draws, levels):
    height, width, channels = rgb.shape
    row_size = width * channels
    block_size = ((width + 1) // 2) * channels
    source = rgb.reshape(height, row_size)
    out = np.empty((height, row_size), np.uint8)
    offsets = np.empty(row_size, np.int16)
    for y in range(height):
        if y % 2 == 0:  # a new row of 2×2 blocks: its grey levels, pixel by pixel
            block_row = draws[(y // 2) * block_size:]
            for x in range(width):
                for c in range(channels):
                    offsets[x * channels + c] = levels[block_row[(x // 2) * channels + c]]
        src, dst = source[y], out[y]
        for k in range(row_size):
            value = np.int16(src[k]) + offsets[k]
            value = value if value > 0 else np.int16(0)
            dst[k] = value if value < 255 else np.int16(255)
    return out.reshape(height, width, channels)


# --- glass reflections, at the glass pixels -----------------------------------------------

def glass_reflections(image: np.ndarray, pixels: np.ndarray, points: np.ndarray,
                      normals: np.ndarray, which: np.ndarray, lamp_positions: np.ndarray,
                      lamp_specular: np.ndarray, up: np.ndarray, f0: float, exponent: float,
                      gain: float, cutoff: float, env_x: np.ndarray, env_y: np.ndarray) -> None:
    """In place on image (P, 3) uint8: for each i in `which` with a finite normal, pixel
    `pixels[i]` (point `points[i]`, normal `normals[i]`, camera frame) becomes
    image·(1 − F) + F·environment + the lamps' highlights, saturated; F is Schlick's
    reflectance with `f0`, the environment radiance is interpolated in (env_x, env_y) at
    the elevation (· `up`) of the reflected ray, a lamp's highlight is
    255 · gain · (n·h)^exponent · F(h·v) · specular, counted where n·h > cutoff.
    All arithmetic in float64.
    """
    _glass_reflections(image, pixels, np.ascontiguousarray(points, np.float32),
                       np.ascontiguousarray(normals, np.float32), which,
                       np.ascontiguousarray(lamp_positions, np.float32).reshape(-1, 3),
                       np.ascontiguousarray(lamp_specular, np.float32).reshape(-1, 3),
                       np.ascontiguousarray(up, np.float32), float(f0), float(exponent),
                       float(gain), float(cutoff), np.asarray(env_x, np.float64),
                       np.asarray(env_y, np.float64))


def _schlick_reference(cos_theta: np.ndarray, f0: float) -> np.ndarray:
    c = 1.0 - np.minimum(np.maximum(cos_theta, 0.0), 1.0)
    c2 = c * c
    return f0 + (1.0 - f0) * (c2 * c2 * c)


def glass_reflections_reference(image: np.ndarray, pixels: np.ndarray, points: np.ndarray,
                                normals: np.ndarray, which: np.ndarray,
                                lamp_positions: np.ndarray, lamp_specular: np.ndarray,
                                up: np.ndarray, f0: float, exponent: float, gain: float,
                                cutoff: float, env_x: np.ndarray, env_y: np.ndarray) -> None:
    """`glass_reflections` in numpy, vectorised over the glass pixels."""
    which = np.asarray(which, np.intp)
    n = np.asarray(normals, np.float32)[which].astype(np.float64)
    keep = np.all(np.isfinite(n), axis=1)
    which, n = which[keep], n[keep]
    nx, ny, nz = n.T
    px, py, pz = np.asarray(points, np.float32)[which].astype(np.float64).T
    inv = -1.0 / np.sqrt(px * px + py * py + pz * pz)
    vx, vy, vz = px * inv, py * inv, pz * inv
    cos_view = nx * vx + ny * vy + nz * vz
    reflect = _schlick_reference(cos_view, f0)
    up = np.asarray(up, np.float32).astype(np.float64)
    elevation = ((2.0 * cos_view * nx - vx) * up[0] + (2.0 * cos_view * ny - vy) * up[1]
                 + (2.0 * cos_view * nz - vz) * up[2])
    env_x, env_y = np.asarray(env_x, np.float64), np.asarray(env_y, np.float64)
    k = np.clip(np.searchsorted(env_x, elevation, side="left") - 1, 0, len(env_x) - 2)
    t = (elevation - env_x[k]) / (env_x[k + 1] - env_x[k])
    radiance = np.where(elevation <= env_x[0], env_y[0],
                        np.where(elevation >= env_x[-1], env_y[-1],
                                 env_y[k] + t * (env_y[k + 1] - env_y[k])))
    added = np.repeat((reflect * radiance)[:, None], 3, axis=1)
    lamps = np.asarray(lamp_positions, np.float32).reshape(-1, 3).astype(np.float64)
    specular = np.asarray(lamp_specular, np.float32).reshape(-1, 3).astype(np.float64)
    for lamp in range(len(lamps)):
        hx, hy, hz = lamps[lamp, 0] - px, lamps[lamp, 1] - py, lamps[lamp, 2] - pz
        inv = 1.0 / np.sqrt(hx * hx + hy * hy + hz * hz)
        hx, hy, hz = hx * inv + vx, hy * inv + vy, hz * inv + vz
        inv = 1.0 / np.sqrt(hx * hx + hy * hy + hz * hz)
        hx, hy, hz = hx * inv, hy * inv, hz * inv
        alignment = nx * hx + ny * hy + nz * hz
        lit = np.flatnonzero(alignment > cutoff)
        # math.pow, not np.power: the libm pow the compiled kernel calls (numpy's SIMD
        # power may differ in the last bit)
        lobe = np.array([math.pow(a, exponent) for a in alignment[lit].tolist()], np.float64)
        strength = gain * lobe * _schlick_reference(
            hx[lit] * vx[lit] + hy[lit] * vy[lit] + hz[lit] * vz[lit], f0)
        for c in range(3):
            added[lit, c] += 255.0 * strength * specular[lamp, c]
    target = np.asarray(pixels)[which]
    value = image[target].astype(np.float64) * (1.0 - reflect)[:, None] + added
    with np.errstate(invalid="ignore"):
        image[target] = np.where(value == value, np.minimum(np.maximum(value, 0.0), 255.0),
                                 0.0).astype(np.uint8)


@njit(cache=True, nogil=True, error_model="numpy")
def _schlick(cos_theta, f0):
    c = 1.0 - min(max(cos_theta, 0.0), 1.0)
    c2 = c * c
    return f0 + (1.0 - f0) * (c2 * c2 * c)


@njit(cache=True, nogil=True, error_model="numpy")
def _glass_reflections(image, pixels, points, normals, which, lamp_positions, lamp_specular, up,
                       f0, exponent, gain, cutoff, env_x, env_y):
    # the lobe (n·h)^e is below 1e-3 of its peak outside n·h > cutoff: those are skipped
    added = np.empty(3)
    for i in which:
        nx, ny, nz = (np.float64(normals[i, 0]), np.float64(normals[i, 1]),
                      np.float64(normals[i, 2]))
        if not (np.isfinite(nx) and np.isfinite(ny) and np.isfinite(nz)):
            continue
        px, py, pz = np.float64(points[i, 0]), np.float64(points[i, 1]), np.float64(points[i, 2])
        inv = -1.0 / math.sqrt(px * px + py * py + pz * pz)
        vx, vy, vz = px * inv, py * inv, pz * inv
        cos_view = nx * vx + ny * vy + nz * vz
        reflect = _schlick(cos_view, f0)
        # the ray the camera sees by reflection, and what the room shows along it
        elevation = ((2.0 * cos_view * nx - vx) * up[0] + (2.0 * cos_view * ny - vy) * up[1]
                     + (2.0 * cos_view * nz - vz) * up[2])
        if elevation <= env_x[0]:
            radiance = env_y[0]
        elif elevation >= env_x[-1]:
            radiance = env_y[-1]
        else:
            k = 0
            while elevation > env_x[k + 1]:
                k += 1
            t = (elevation - env_x[k]) / (env_x[k + 1] - env_x[k])
            radiance = env_y[k] + t * (env_y[k + 1] - env_y[k])
        added[:] = reflect * radiance
        for lamp in range(len(lamp_positions)):
            hx = lamp_positions[lamp, 0] - px
            hy = lamp_positions[lamp, 1] - py
            hz = lamp_positions[lamp, 2] - pz
            inv = 1.0 / math.sqrt(hx * hx + hy * hy + hz * hz)
            hx, hy, hz = hx * inv + vx, hy * inv + vy, hz * inv + vz
            inv = 1.0 / math.sqrt(hx * hx + hy * hy + hz * hz)
            hx, hy, hz = hx * inv, hy * inv, hz * inv
            alignment = nx * hx + ny * hy + nz * hz
            if alignment > cutoff:
                strength = gain * alignment ** exponent * _schlick(
                    hx * vx + hy * vy + hz * vz, f0)
                for c in range(3):
                    added[c] += 255.0 * strength * lamp_specular[lamp, c]
        pixel = pixels[i]
        for c in range(3):
            value = image[pixel, c] * (1.0 - reflect) + added[c]
            image[pixel, c] = np.uint8(min(max(value, 0.0), 255.0)) if value == value else 0


# --- surface normals and incidence, at the shiny (glass and metal) pixels ------------------

def surface_normals(depth: np.ndarray, K: np.ndarray, rows: np.ndarray, cols: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 3) and unit normals (N, 3) facing the camera at pixels (rows, cols), float32.

    For P(u, v) = Z(u, v)·K⁻¹(u, v, 1), the normal ∂P/∂u × ∂P/∂v is proportional to
    (fx·Z_u, fy·Z_v, −(u − cx)·Z_u − (v − cy)·Z_v − Z) — facing the camera — with Z_u, Z_v
    central differences of the depth (one-sided at the image border, half the step). Where
    a neighbour has no depth the normal is NaN.
    """
    fx, fy, cx, cy = (np.float32(v) for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    return _surface_normals(np.ascontiguousarray(depth, np.float32), fx, fy, cx, cy,
                            np.asarray(rows, np.intp), np.asarray(cols, np.intp))


@njit(cache=True, nogil=True, error_model="numpy")
def _surface_normals(depth, fx, fy, cx, cy, rows, cols):
    height, width = depth.shape
    n = len(rows)
    points = np.empty((n, 3), np.float32)
    normals = np.empty((n, 3), np.float32)
    half = np.float32(0.5)
    for i in range(n):
        r, c = rows[i], cols[i]
        z_u = (depth[r, min(c + 1, width - 1)] - depth[r, max(c - 1, 0)]) * half
        z_v = (depth[min(r + 1, height - 1), c] - depth[max(r - 1, 0), c]) * half
        z = depth[r, c]
        u = np.float32(c) - cx
        v = np.float32(r) - cy
        nx, ny, nz = fx * z_u, fy * z_v, -(u * z_u + v * z_v + z)
        norm = np.float32(math.sqrt(nx * nx + ny * ny + nz * nz))
        normals[i, 0], normals[i, 1], normals[i, 2] = nx / norm, ny / norm, nz / norm
        points[i, 0], points[i, 1], points[i, 2] = u * (z / fx), v * (z / fy), z
    return points, normals


def incidence_cosine(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(N,) float32 |cos| of the angle between each viewing ray and its surface normal."""
    return _incidence_cosine(np.ascontiguousarray(points, np.float32),
                             np.ascontiguousarray(normals, np.float32))


@njit(cache=True, nogil=True, error_model="numpy")
def _incidence_cosine(points, normals):
    out = np.empty(len(points), np.float32)
    for i in range(len(points)):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        norm = np.float32(math.sqrt(px * px + py * py + pz * pz))
        out[i] = abs(normals[i, 0] * (px / norm) + normals[i, 1] * (py / norm)
                     + normals[i, 2] * (pz / norm))
    return out


def surface_normals_reference(depth: np.ndarray, K: np.ndarray, rows: np.ndarray,
                              cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`surface_normals` in plain numpy."""
    fx, fy, cx, cy = (np.float32(v) for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    depth = np.asarray(depth, np.float32)
    height, width = depth.shape
    rows, cols = np.asarray(rows, np.intp), np.asarray(cols, np.intp)
    z_of = depth.ravel()
    flat = rows * width
    flat += cols
    points = np.empty((len(flat), 3), np.float32)
    normals = np.empty((len(flat), 3), np.float32)
    half = np.float32(0.5)
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN depth: NaN normals
        z_u = z_of[flat + (cols < width - 1)]  # (neighbour indices cut at the border)
        z_u -= z_of[flat - (cols > 0)]
        z_u *= half
        z_v = z_of[flat + width * (rows < height - 1)]
        z_v -= z_of[flat - width * (rows > 0)]
        z_v *= half
        z = z_of[flat]
        u = cols.astype(np.float32)
        u -= cx
        v = rows.astype(np.float32)
        v -= cy
        nx, ny = fx * z_u, fy * z_v
        nz = u * z_u
        nz += v * z_v
        nz += z
        np.negative(nz, out=nz)
        norm = nx * nx
        norm += ny * ny
        norm += nz * nz
        np.sqrt(norm, out=norm)
        for axis, component in enumerate((nx, ny, nz)):
            np.divide(component, norm, out=normals[:, axis])
        np.multiply(u, z / fx, out=points[:, 0])
        np.multiply(v, z / fy, out=points[:, 1])
    points[:, 2] = z
    return points, normals


def incidence_cosine_reference(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """`incidence_cosine` in plain numpy."""
    points = np.asarray(points, np.float32)
    normals = np.asarray(normals, np.float32)
    px, py, pz = points[:, 0], points[:, 1], points[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        norm = np.sqrt(px * px + py * py + pz * pz)
        return np.abs(normals[:, 0] * (px / norm) + normals[:, 1] * (py / norm)
                      + normals[:, 2] * (pz / norm))
