"""The IR image of a structured-light sensor, traced the way its light goes.

A path tracer cannot light a wall *through* a glass from a point projector (the path
projector → glass → wall → glass → camera has two specular chains around one diffuse
bounce: no sampled direction ever reaches a point light). So the projector's dots are
traced as what they are, thin beams: each dot's rays follow Fresnel reflection and
refraction (Mitsuba's BSDF sampling) until they land on a rough surface. The camera's rays
do the same from the other end, and each rough point the camera sees gathers the dots that
landed around it (a Gaussian footprint that grows with the beam's length), weighted by the
surface's BSDF (Mitsuba's `eval`). That is photon mapping with the pattern's dots as the
photons; it gives holes, displaced dots and see-through readings without a rule for any of
them.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np
from scipy.spatial import cKDTree

_NEIGHBOURS = 6  # dots gathered per camera sample, at most
_FOOTPRINT_REACH = 3.0  # σ: dots farther than this from a camera sample are left out


@dataclass(frozen=True)
class SurfaceHits:
    """Rays that ended on a rough (non-delta) surface, after their specular events."""

    ray: np.ndarray  # (M,) index of the ray
    point: np.ndarray  # (M, 3) where it landed
    origin: np.ndarray  # (M, 3) start of its last segment
    direction: np.ndarray  # (M, 3) unit direction of its last segment
    throughput: np.ndarray  # (M,) Fresnel weight of its specular events
    length: np.ndarray  # (M,) path length from the ray's start
    normal: np.ndarray  # (M, 3) shading normal there
    albedo: np.ndarray  # (M,) diffuse reflectance there (IR: the first channel)
    glossy: np.ndarray  # (M,) bool: a glossy BSDF (rough metal), which `eval` must weigh


def _np(value) -> np.ndarray:
    return value.numpy()


def padded_size(count: int) -> int:
    """`count` rounded up to a quarter-octave step, 2^k · (1, 1.25, 1.5 or 1.75), at least
    1024: Dr.Jit compiles a kernel for each array size it meets, so batches come in few
    sizes and frames reuse the kernels, while at most a fifth of a batch is padding."""
    if count <= 1024:
        return 1024
    step = 1 << ((count - 1).bit_length() - 3)  # a quarter of the power of two below
    return -(-count // step) * step


def _pad(values: np.ndarray, size: int, fill: float = 0.0) -> np.ndarray:
    """`values` (N, ...) with rows of `fill` up to `size`, as a contiguous array."""
    out = np.full((size,) + values.shape[1:], fill, values.dtype)
    out[:len(values)] = values
    return out


def _pad_columns(values: np.ndarray, size: int, fill: float = 0.0) -> np.ndarray:
    """`values` (C, N) with columns of `fill` up to `size`: Dr.Jit's layout, one row a
    component, so that no array is transposed on its way in or out."""
    out = np.full((values.shape[0], size), fill, values.dtype)
    out[:, :values.shape[1]] = values
    return out


def _evaluate(*values) -> None:
    """Runs the kernel that computes `values` at once (Dr.Jit is lazy: reading each alone
    would trace the rays again for each)."""
    import drjit  # installed with mitsuba (the raytrace extra)

    drjit.eval(*values)


def trace_to_surfaces(mi: ModuleType, scene, origins: np.ndarray, directions: np.ndarray,
                      rng: np.random.Generator, max_bounces: int) -> SurfaceHits:
    """Follows each ray through reflections and refractions (sampled by their Fresnel
    weights) to the first rough surface it meets; rays that leave the scene are dropped.
    After each event only the rays still travelling are traced on. Points and directions
    stay (3, N) inside, as Dr.Jit holds them."""
    lanes = np.arange(len(origins))
    origin = np.ascontiguousarray(np.asarray(origins, np.float32).T)
    direction = np.ascontiguousarray(np.asarray(directions, np.float32).T)
    throughput = np.ones(len(lanes), np.float32)
    length = np.zeros(len(lanes), np.float32)
    context = mi.BSDFContext()
    parts = []
    for _ in range(max_bounces + 1):
        count, size = len(lanes), padded_size(len(lanes))
        # the padding rays start far off and point away from everything: they meet nothing
        ray = mi.Ray3f(mi.Point3f(_pad_columns(origin, size, 1e7)),
                       mi.Vector3f(_pad_columns(direction, size, 1.0)))
        si = scene.ray_intersect(ray)
        bsdf = si.bsdf(ray)
        flags = bsdf.flags()
        is_valid = si.is_valid()
        is_delta = mi.has_flag(flags, mi.BSDFFlags.Delta)
        is_glossy = mi.has_flag(flags, mi.BSDFFlags.Glossy)
        albedo = bsdf.eval_diffuse_reflectance(si, is_valid)
        _evaluate(si, bsdf, is_valid, is_delta, is_glossy, albedo)
        valid, delta = _np(is_valid)[:count], _np(is_delta)[:count]
        length = length + np.where(valid, _np(si.t)[:count], 0.0).astype(np.float32)
        ended = np.flatnonzero(valid & ~delta)
        if len(ended):
            parts.append((lanes[ended], _np(si.p)[:, ended], origin[:, ended],
                          direction[:, ended], throughput[ended], length[ended],
                          _np(si.sh_frame.n)[:, ended], _np(albedo[0])[ended],
                          _np(is_glossy)[ended]))
        going = np.flatnonzero(valid & delta)
        if len(going) == 0:
            break
        samples = _pad_columns(rng.random((3, count), dtype=np.float32), size)
        sample, weight = bsdf.sample(context, si, mi.Float(samples[0]),
                                     mi.Point2f(samples[1:]), mi.Bool(_pad(valid & delta, size)))
        onward = si.spawn_ray(si.to_world(sample.wo))
        _evaluate(onward, weight)
        lanes, length = lanes[going], length[going]
        throughput = throughput[going] * _np(weight[0])[going]
        origin = _np(onward.o)[:, going]
        direction = _np(onward.d)[:, going]
    if not parts:
        empty = np.zeros((0, 3), np.float32)
        return SurfaceHits(np.zeros(0, np.intp), empty, empty, empty, np.zeros(0, np.float32),
                           np.zeros(0, np.float32), empty, np.zeros(0, np.float32),
                           np.zeros(0, bool))
    columns = [np.concatenate(c, axis=-1) for c in zip(*parts)]
    return SurfaceHits(*(np.ascontiguousarray(c.T) if c.ndim == 2 else c for c in columns))


@dataclass(frozen=True)
class DotPairs:
    """(camera hit, dot) pairs within the dot's footprint: the hit's and the dot's index,
    the dot's σ there and their distance."""

    hit: np.ndarray
    near: np.ndarray
    spot: np.ndarray
    gap: np.ndarray


def dot_pairs(tree: cKDTree | None, sigma: np.ndarray, points: np.ndarray, hits: np.ndarray) -> DotPairs:
    """The pairs of camera hits `hits` (indices into `points`, ascending) and the dots of
    `tree` (σ `sigma` each) within `_FOOTPRINT_REACH` σ, `_NEIGHBOURS` at most a hit."""
    if len(hits) == 0:
        none = np.zeros(0, np.intp)
        return DotPairs(none, none, np.zeros(0, np.float32), np.zeros(0, np.float32))
    distance, index = tree.query(points[hits], k=_NEIGHBOURS,
                                 distance_upper_bound=_FOOTPRINT_REACH * float(sigma.max()),
                                 workers=-1)
    # "none found" is index len(dots) at distance inf
    spots = np.append(sigma, np.float32(0.0))[index]
    gaps = distance.astype(np.float32)
    pair = np.flatnonzero(gaps < _FOOTPRINT_REACH * spots)
    return DotPairs(hits[pair // index.shape[1]], index.ravel()[pair], spots.ravel()[pair],
                    gaps.ravel()[pair])


@dataclass(frozen=True)
class DotFootprints:
    """What the gathering needs of the dots: their kd-tree and σ (`dot_sigma_rad` · beam
    length), and Mitsuba's BSDF values for the pairs on glossy surfaces (rough metal), which
    are evaluated with the tracing so that the gathering itself is numpy alone."""

    tree: cKDTree | None
    sigma: np.ndarray
    glossy: DotPairs
    glossy_values: np.ndarray


def dot_footprints(mi: ModuleType, scene, camera: SurfaceHits, dots: SurfaceHits,
                   dot_sigma_rad: float) -> DotFootprints:
    """The dots' footprints, and the BSDF at each glossy camera hit for light along each
    nearby dot's last segment (the camera's last segment traced again for Mitsuba's `eval`)."""
    sigma = (dot_sigma_rad * dots.length).astype(np.float32)
    tree = cKDTree(dots.point) if len(dots.ray) and len(camera.ray) else None
    hits = np.flatnonzero(camera.glossy) if tree is not None else np.zeros(0, np.intp)
    glossy = dot_pairs(tree, sigma, camera.point, hits)
    values = np.zeros(len(glossy.hit), np.float32)
    if len(glossy.hit):
        pick, size = glossy.hit, padded_size(len(glossy.hit))
        ray = mi.Ray3f(mi.Point3f(_pad(camera.origin[pick], size, 1e7).T),
                       mi.Vector3f(_pad(camera.direction[pick], size, 1.0).T))
        si = scene.ray_intersect(ray)
        bsdf = si.bsdf(ray)
        to_light = si.to_local(mi.Vector3f(_pad(-dots.direction[glossy.near], size, 1.0).T))
        evaluated = bsdf.eval(mi.BSDFContext(), si, to_light, si.is_valid())
        _evaluate(evaluated)
        values = np.nan_to_num(_np(evaluated)[0][:len(pick)])
    return DotFootprints(tree, sigma, glossy, values)


def gather_dots(camera: SurfaceHits, dots: SurfaceHits, dot_power: np.ndarray,
                footprints: DotFootprints) -> np.ndarray:
    """(M,) radiance toward the camera at each camera hit: the dots around it, each a
    Gaussian spot of its footprint's σ, times the surface's BSDF. Numpy only."""
    if footprints.tree is None:
        return np.zeros(len(camera.ray))
    pairs = dot_pairs(footprints.tree, footprints.sigma, camera.point,
                      np.arange(len(camera.ray)))
    hit, near, spot, gap = pairs.hit, pairs.near, pairs.spot, pairs.gap
    if len(hit) == 0:
        return np.zeros(len(camera.ray))
    irradiance = dot_power[near] * np.exp(-0.5 * (gap / spot) ** 2) / (2 * np.pi * spot ** 2)
    # the BSDF at the camera's point for light along the dot's last segment, times cos θ
    # toward the light (a beam's irradiance is per area normal to it); Lambertian surfaces
    # lit from the camera's side: albedo / π · |cos θ|
    normal = camera.normal[hit]
    cos_light = -np.einsum("ij,ij->i", normal, dots.direction[near])
    cos_view = -np.einsum("ij,ij->i", camera.normal, camera.direction)[hit]
    value = np.where(cos_light * cos_view > 0, camera.albedo[hit] / np.pi * np.abs(cos_light), 0.0)
    glossy = np.flatnonzero(camera.glossy[hit])
    if len(glossy):  # the same pairs, in the same order, as `footprints.glossy`
        value[glossy] = footprints.glossy_values
    return np.bincount(hit, weights=irradiance * value, minlength=len(camera.ray))


def pixel_rays(K: np.ndarray, width: int, height: int, samples: int, rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray]:
    """(P·S, 3) unit ray directions in the optical frame, S samples a pixel stratified over
    it (a √S × √S grid of cells, one jittered sample in each; S is rounded to a square), and
    (P·S,) the flat pixel index of each."""
    side = max(1, int(round(np.sqrt(samples))))
    cells = (np.arange(side) + 0.5) / side - 0.5
    cell_u, cell_v = (c.ravel() for c in np.meshgrid(cells, cells))
    v, u = np.divmod(np.arange(width * height), width)
    count = side * side
    pixel = np.repeat(np.arange(width * height), count)
    jitter = (rng.random((2, len(pixel))) - 0.5) / side
    points = np.stack([np.repeat(u, count) + np.tile(cell_u, width * height) + jitter[0],
                       np.repeat(v, count) + np.tile(cell_v, width * height) + jitter[1],
                       np.ones(len(pixel))])
    directions = (np.linalg.inv(K) @ points).T
    return directions / np.linalg.norm(directions, axis=1, keepdims=True), pixel
