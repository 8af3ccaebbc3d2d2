"""Meshes of a defined object: render mesh, model points, convex collision pieces, mass.

All meshes are in metres, z up, origin at the centre of the bottom face (the object's
body frame when it stands upright on the table at that point). For MuJoCo, hand a
mesh's ``vertices`` (float64 (N, 3)) and ``faces`` (int (M, 3)) to ``MjSpec.add_mesh``
as ``uservert=mesh.vertices.ravel()`` and ``userface=mesh.faces.ravel()``; no files needed.

Collision is a compound of convex pieces (MuJoCo collides meshes as their convex hulls):

- solid parts (a foot, a stem, a closed bottle, the floor of a vessel) are convex hulls of
  frustum rings, one piece per run of the profile that is convex to within 1 mm;
- hollow parts are a wall of ``WALL_SECTORS`` annular sectors per height band, the outer
  face on the true outer surface and the wall at least ``MIN_COLLISION_WALL`` thick,
  thickened inwards (real 1–2 mm glass walls collide badly); the floor is at least as thick;
- where that thickened cavity is narrower than ``SOLID_CAVITY_RADIUS`` (a test tube, a
  graduated cylinder's tube, a flask neck), and everywhere below such a narrowing (the
  body of an Erlenmeyer flask), the cavity is collided as solid: no finger reaches in
  there, and fewer pieces step faster. Only a cavity open to the rim and at least
  ``SOLID_CAVITY_RADIUS`` deep stays hollow.
"""

from __future__ import annotations

from functools import cache
from typing import NamedTuple

import numpy as np
import trimesh

from .definition import ObjectDefinition
from .profile import offset_inwards, radius_at

RENDER_SEGMENTS = 64  # facets around the axis of the render mesh
HULL_SEGMENTS = 32  # facets around the axis of a solid collision piece
WALL_SECTORS = 12  # convex sectors around a hollow collision band
MIN_COLLISION_WALL = 0.008  # m: thinner, a pad pressing in reaches the inner face and its contact normal flips
SOLID_CAVITY_RADIUS = 0.015  # m: collision cavities narrower than this are filled
BAND_TOLERANCE = 1e-3  # m: how far a collision piece may stick out beyond the profile
MAX_WALL_EXCESS = 3e-3  # m: how much thicker than MIN_COLLISION_WALL a merged wall band may get
_EPS = 1e-9


class MassProperties(NamedTuple):
    """Mass (kg), centre of mass (3,) and inertia (3, 3) about the centre of mass, body axes."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def render_mesh(defn: ObjectDefinition) -> trimesh.Trimesh:
    """Watertight mesh of the object, hollow where it is hollow, closed at the rim."""
    return _render_mesh(defn).copy()


def outer_shell(defn: ObjectDefinition) -> trimesh.Trimesh:
    """The outside surface only (bottom and side; top too for a solid body)."""
    return _outer_shell(defn).copy()


def model_points(defn: ObjectDefinition, n: int = 1000, rng: np.random.Generator | None = None) -> np.ndarray:
    """`n` points on the outer shell at true size (pose templates, thesis §4.1), area-uniform.

    Deterministic for a given Generator state; `rng=None` means a fixed seed of 0.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    points, _ = trimesh.sample.sample_surface(_outer_shell(defn), n, seed=rng)
    return np.asarray(points, dtype=float)


def collision_pieces(defn: ObjectDefinition) -> list[trimesh.Trimesh]:
    """Convex pieces whose union is the object for contact, hollow where it matters."""
    return [piece.copy() for piece in _collision_pieces(defn)]


def collision_piece_count(defn: ObjectDefinition) -> int:
    """len(collision_pieces(defn)), without copying the pieces (one count per placed object)."""
    return len(_collision_pieces(defn))


def mass_properties(defn: ObjectDefinition) -> MassProperties:
    """Mass, centre of mass and inertia of the render mesh filled at the definition's density."""
    mesh = _render_mesh(defn)
    volume = mesh.volume
    return MassProperties(
        mass=float(volume * defn.density),
        com=np.array(mesh.center_mass, dtype=float),
        inertia=np.array(mesh.moment_inertia, dtype=float) * defn.density,
    )


def mass(defn: ObjectDefinition) -> float:
    """Mass in kg: render-mesh volume times density."""
    return mass_properties(defn).mass


@cache
def _render_mesh(defn: ObjectDefinition) -> trimesh.Trimesh:
    outer = defn.profile.array()
    if defn.profile.hollow:
        inner = defn.profile.inner()
        section = np.vstack([[0.0, 0.0], outer, inner[::-1], [0.0, inner[0, 1]]])
    else:
        section = np.vstack([[0.0, 0.0], outer, [0.0, outer[-1, 1]]])
    return _revolve(section)


@cache
def _outer_shell(defn: ObjectDefinition) -> trimesh.Trimesh:
    outer = defn.profile.array()
    section = np.vstack([[0.0, 0.0], outer])
    if not defn.profile.hollow:
        section = np.vstack([section, [0.0, outer[-1, 1]]])
    return _revolve(section)


def _revolve(section: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.creation.revolve(section, sections=RENDER_SEGMENTS)
    if mesh.is_volume and mesh.volume < 0:
        mesh.invert()
    return mesh


@cache
def _collision_pieces(defn: ObjectDefinition) -> tuple[trimesh.Trimesh, ...]:
    profile = defn.profile
    outer = profile.array()
    z = outer[:, 1]
    cavity = None
    z_floor = np.inf
    if profile.hollow:
        z_floor = max(profile.cavity_from, MIN_COLLISION_WALL)
        if z_floor < z[-1] - MIN_COLLISION_WALL:
            cavity = offset_inwards(outer, max(profile.wall, MIN_COLLISION_WALL), z_floor)
            z = np.union1d(z, [z_floor, *_crossings(cavity, SOLID_CAVITY_RADIUS)])
    r_out = radius_at(outer, z)
    r_in = np.full_like(z, -np.inf)
    if cavity is not None:
        in_cavity = z >= z_floor - _EPS
        r_in[in_cavity] = np.interp(z[in_cavity], cavity[:, 1], cavity[:, 0])
    hollow = [
        bool(z[i] >= z_floor - _EPS and min(r_in[i], r_in[i + 1]) >= SOLID_CAVITY_RADIUS - 1e-6)
        for i in range(len(z) - 1)
    ]
    # Only the cavity reachable from the rim is hollow; below a narrow neck it is filled,
    # and so is a hollow run too shallow to take a finger (a flared lip above a neck).
    top_run = len(hollow)
    while top_run > 0 and hollow[top_run - 1]:
        top_run -= 1
    if z[-1] - z[top_run] < SOLID_CAVITY_RADIUS:
        top_run = len(hollow)
    pieces = _solid_hulls(z[: top_run + 1], r_out[: top_run + 1])
    if top_run < len(hollow):
        pieces += _wall_sectors(z[top_run:], r_out[top_run:], r_in[top_run:])
    return tuple(pieces)


def _crossings(curve: np.ndarray, radius: float) -> list[float]:
    """Heights where the (r, z) curve crosses the given radius."""
    d = curve[:, 0] - radius
    out = []
    for i in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
        t = d[i] / (d[i] - d[i + 1])
        out.append(float(curve[i, 1] + t * (curve[i + 1, 1] - curve[i, 1])))
    return out


def _solid_hulls(z: np.ndarray, r: np.ndarray) -> list[trimesh.Trimesh]:
    """One hull of frustum rings per run of the profile that is convex to within BAND_TOLERANCE."""
    return [
        trimesh.convex.convex_hull(np.vstack([_ring(r[i], z[i], HULL_SEGMENTS) for i in range(a, b + 1)]))
        for a, b in _bands(z, lambda s: _concavity_gap(z[s], r[s]) <= BAND_TOLERANCE)
    ]


def _concavity_gap(z: np.ndarray, r: np.ndarray) -> float:
    """How far the hull of these rings sticks out beyond the profile (0 when r(z) is concave)."""
    hull = [0]
    for k in range(1, len(z)):
        while len(hull) >= 2:
            a, b = hull[-2], hull[-1]
            cross = (z[b] - z[a]) * (r[k] - r[a]) - (r[b] - r[a]) * (z[k] - z[a])
            if cross >= 0:  # b lies on or below the chord a–k: not on the upper envelope
                hull.pop()
            else:
                break
        hull.append(k)
    return float(np.max(np.interp(z, z[hull], r[hull]) - r))


def _wall_sectors(z: np.ndarray, r_out: np.ndarray, r_in: np.ndarray) -> list[trimesh.Trimesh]:
    """Annular sectors around the axis, one ring of them per height band of the hollow run.

    Bands are merged while the hulls stay within BAND_TOLERANCE outside the profile and
    within MAX_WALL_EXCESS of extra wall inside it.
    """
    half = np.pi / WALL_SECTORS
    pieces = []
    for a, b in _bands(z, lambda s: _concavity_gap(z[s], r_out[s]) <= BAND_TOLERANCE
                       and _concavity_gap(z[s], -r_in[s]) <= MAX_WALL_EXCESS):
        for k in range(WALL_SECTORS):
            phi = 2 * half * k + np.array([0.0, half, 2 * half])
            out = [_arc(r_out[i] / np.cos(half / 2), z[i], phi) for i in range(a, b + 1)]
            inn = [_arc(r_in[i], z[i], phi[[0, 2]]) for i in range(a, b + 1)]
            pieces.append(trimesh.convex.convex_hull(np.vstack(out + inn)))
    return pieces


def _bands(z: np.ndarray, fits) -> list[tuple[int, int]]:
    """Greedy runs [a, b] of breakpoints such that fits(slice(a, b + 1)) holds."""
    runs = []
    start = 0
    while start < len(z) - 1:
        end = start + 1
        while end + 1 < len(z) and fits(slice(start, end + 2)):
            end += 1
        runs.append((start, end))
        start = end
    return runs


def _arc(radius: float, z: float, phi: np.ndarray) -> np.ndarray:
    return np.column_stack([radius * np.cos(phi), radius * np.sin(phi), np.full(len(phi), z)])


def _ring(radius: float, z: float, segments: int) -> np.ndarray:
    """Polygon of the circle at height z, circumscribed so that it contains the circle."""
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    return _arc(radius / np.cos(np.pi / segments), z, phi)
