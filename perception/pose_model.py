"""A known object as perception uses it: surface points, its shape, and its silhouettes.

A `PoseModel` is an object at true size in its own frame (origin at the centre of the
bottom face, z up along its axis; metres): ~1000 surface points (the thesis's templates
are drawn from them) and, for exact silhouettes, either its outer profile r(z) — a solid
of revolution, whose yaw no image can show — or a triangle mesh. `from_mesh` takes any
mesh and finds out whether it is a solid of revolution; nothing downstream assumes it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

import cv2
import numpy as np
import trimesh

MODEL_POINTS = 1000  # thesis §4.1.1: more costs time for no gain
RING_POINTS = 16  # points around each profile ring: a 16-gon is within 2 % of the circle
PROFILE_BINS = 24  # height bands a mesh is cut into to read its profile
REVOLUTION_TOLERANCE = 0.02  # radius spread within a band, of the widest radius: still round


@dataclass(frozen=True)
class PoseModel:
    """An object perception can recognise and place.

    `points` (N, 3) lie on its surface; `profile` (M, 2) [r, z] is its outer radius over
    height for a solid of revolution about z (`symmetric`), else None and the silhouette
    comes from `mesh_vertices` / `mesh_faces`.
    """

    name: str
    points: np.ndarray = field(repr=False)
    profile: np.ndarray | None = field(default=None, repr=False)
    mesh_vertices: np.ndarray | None = field(default=None, repr=False)
    mesh_faces: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        points = np.asarray(self.points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 10:
            raise ValueError(f"PoseModel {self.name!r}: points must be (N >= 10, 3), got shape "
                             f"{points.shape}")
        object.__setattr__(self, "points", points)
        if self.profile is not None:
            profile = np.asarray(self.profile, dtype=float)
            if profile.ndim != 2 or profile.shape[1] != 2 or len(profile) < 2:
                raise ValueError(f"PoseModel {self.name!r}: profile must be (M >= 2, 2) [r, z] "
                                 f"points, got shape {profile.shape}")
            if np.any(profile[:, 0] < 0) or np.any(np.diff(profile[:, 1]) < 0):
                raise ValueError(f"PoseModel {self.name!r}: profile radii must be >= 0 and its "
                                 "heights non-decreasing")
            object.__setattr__(self, "profile", profile)
        elif self.mesh_vertices is None or self.mesh_faces is None:
            raise ValueError(f"PoseModel {self.name!r}: give a profile (solid of revolution) or "
                             "a mesh (mesh_vertices and mesh_faces)")
        else:
            object.__setattr__(self, "mesh_vertices", np.asarray(self.mesh_vertices, float))
            object.__setattr__(self, "mesh_faces", np.asarray(self.mesh_faces, np.int32))

    @cached_property
    def rings(self) -> np.ndarray:
        """(M, RING_POINTS, 3) points round each profile ring (a solid of revolution)."""
        angles = np.linspace(0.0, 2 * np.pi, RING_POINTS, endpoint=False)
        radius, height = self.profile[:, 0], self.profile[:, 1]
        ring = np.stack([np.cos(angles), np.sin(angles), np.zeros(RING_POINTS)], axis=1)
        return radius[:, None, None] * ring[None] + height[:, None, None] * [0, 0, 1.0]

    @property
    def symmetric(self) -> bool:
        """A solid of revolution about its z axis: its yaw cannot be seen."""
        return self.profile is not None

    @property
    def height(self) -> float:
        return float(self.points[:, 2].max())

    @property
    def max_radius(self) -> float:
        """Widest distance of the surface from the z axis (m)."""
        if self.profile is not None:
            return float(self.profile[:, 0].max())
        return float(np.hypot(self.mesh_vertices[:, 0], self.mesh_vertices[:, 1]).max())

    @property
    def foot_radius(self) -> float:
        """Radius of the footprint: how far the bottom reaches from the axis (m)."""
        if self.profile is not None:
            return float(self.profile[0, 0])
        low = self.points[self.points[:, 2] <= self.points[:, 2].min() + 0.005]
        return float(np.hypot(low[:, 0], low[:, 1]).max())

    @classmethod
    def from_profile(cls, name: str, profile: np.ndarray, n_points: int = MODEL_POINTS,
                     seed: int = 0) -> "PoseModel":
        """A solid of revolution from its outer profile [r, z] (m, z increasing)."""
        profile = np.asarray(profile, dtype=float)
        section = np.vstack([[0.0, profile[0, 1]], profile])
        mesh = trimesh.creation.revolve(section, sections=64)
        points, _ = trimesh.sample.sample_surface(mesh, n_points, seed=seed)
        return cls(name, np.asarray(points), profile=profile)

    @classmethod
    def from_mesh(cls, name: str, mesh: trimesh.Trimesh, n_points: int = MODEL_POINTS,
                  seed: int = 0) -> "PoseModel":
        """Any mesh in the object frame (bottom centre, z up, metres). A solid of revolution
        about z is recognised and kept as its profile; anything else keeps its mesh."""
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            raise TypeError(f"PoseModel {name!r}: from_mesh needs a trimesh.Trimesh with faces")
        points, _ = trimesh.sample.sample_surface(mesh, n_points, seed=seed)
        points = np.asarray(points, dtype=float)
        profile = revolution_profile(np.asarray(mesh.vertices, float), points)
        if profile is not None:
            return cls(name, points, profile=profile)
        return cls(name, points, mesh_vertices=np.asarray(mesh.vertices, float),
                   mesh_faces=np.asarray(mesh.faces, np.int32))


def revolution_profile(vertices: np.ndarray, points: np.ndarray) -> np.ndarray | None:
    """The outer profile [r, z] of a surface that is a solid of revolution about z (its
    radius the same all round in every height band, to `REVOLUTION_TOLERANCE` of the widest
    radius), or None."""
    radius = np.hypot(points[:, 0], points[:, 1])
    z = points[:, 2]
    if abs(points[:, 0].mean()) > 0.05 * radius.max() or abs(points[:, 1].mean()) > \
            0.05 * radius.max():
        return None  # not centred on the z axis
    edges = np.linspace(z.min(), z.max(), PROFILE_BINS + 1)
    profile = []
    for low, high in zip(edges, edges[1:]):
        inside = (z >= low) & (z <= high)
        if np.count_nonzero(inside) < 8:
            continue
        angles = np.arctan2(points[inside, 1], points[inside, 0])
        band = radius[inside]
        # the outer surface in every direction: the widest radius per angular sector
        sectors = np.floor((angles + np.pi) / (2 * np.pi) * 8).astype(int) % 8
        widest = [band[sectors == s].max() for s in range(8) if np.any(sectors == s)]
        if len(widest) < 6 or np.ptp(widest) > REVOLUTION_TOLERANCE * radius.max():
            return None
        profile.append([float(np.max(widest)), 0.5 * (low + high)])
    vz = vertices[:, 2]
    bottom = np.hypot(*vertices[vz <= vz.min() + 1e-6, :2].T).max()
    top = np.hypot(*vertices[vz >= vz.max() - 1e-6, :2].T).max()
    return np.array([[bottom, vz.min()], *profile, [top, vz.max()]])


class TableAxes(Protocol):
    """Up (towards the camera's side of the table) and two axes along it, camera frame
    (`perception.detection.table_plane.TableFrame` is one)."""

    up: np.ndarray
    across: np.ndarray
    along: np.ndarray


def upright_pose(foot: np.ndarray, axes: TableAxes, yaw: float = 0.0) -> np.ndarray:
    """camera_from_object of an object standing with its bottom centre at `foot` (camera
    frame), z along the table's up, turned by `yaw` about it."""
    c, s = np.cos(yaw), np.sin(yaw)
    x = c * axes.across + s * axes.along
    up = axes.up
    pose = np.eye(4)
    pose[:3, 0] = x
    pose[:3, 1] = (up[1] * x[2] - up[2] * x[1], up[2] * x[0] - up[0] * x[2],
                   up[0] * x[1] - up[1] * x[0])  # up × x (np.cross costs more than a pose)
    pose[:3, 2] = up
    pose[:3, 3] = foot
    return pose


def project(points: np.ndarray, camera_from_object: np.ndarray, K: np.ndarray,
            scale: float = 1.0) -> np.ndarray:
    """(N, 2) pixel coordinates (×`scale`) of object-frame points."""
    in_camera = points @ camera_from_object[:3, :3].T + camera_from_object[:3, 3]
    projected = in_camera @ np.asarray(K, dtype=float).T
    return scale * projected[:, :2] / projected[:, 2:3]


def silhouette_polygons(model: PoseModel, camera_from_object: np.ndarray, K: np.ndarray,
                        scale: float = 1.0) -> list[np.ndarray]:
    """Convex polygons (int32 (n, 2) pixel x, y, at `scale`) whose union is the model's
    silhouette at a pose: the frustums between consecutive profile rings of a solid of
    revolution, or the projected triangles of a mesh."""
    if model.profile is not None:
        rings = model.rings
        pixels = np.round(project(rings.reshape(-1, 3), camera_from_object, K, scale)
                          ).astype(np.int32).reshape(len(rings), RING_POINTS, 2)
        return [cv2.convexHull(pixels[i:i + 2].reshape(-1, 2)).reshape(-1, 2)
                for i in range(len(rings) - 1)]
    pixels = np.round(project(model.mesh_vertices, camera_from_object, K, scale)
                      ).astype(np.int32)
    return list(pixels[model.mesh_faces])


def draw_polygons(image: np.ndarray, polygons: list[np.ndarray],
                  offset: tuple[int, int] = (0, 0), value: int = 1) -> None:
    """Fills each convex polygon into `image` (in place), its pixels shifted by −`offset`
    (x, y). One at a time: OpenCV's many-polygon fills use the even–odd rule, which would
    cut the overlap of two triangles out of their union."""
    shift = np.array(offset, np.int32)
    for polygon in polygons:
        cv2.fillConvexPoly(image, polygon - shift, value)


def silhouette(model: PoseModel, camera_from_object: np.ndarray, K: np.ndarray,
               scale: float = 1.0) -> tuple[np.ndarray, tuple[int, int]]:
    """The model's silhouette at a pose, in an image whose pixels are the frame's times
    `scale`: a bool mask cropped to its box, and the box's top-left (row, col) there."""
    polygons = silhouette_polygons(model, camera_from_object, K, scale)
    corners = np.concatenate(polygons)
    low, high = corners.min(axis=0), corners.max(axis=0)
    out = np.zeros((high[1] - low[1] + 1, high[0] - low[0] + 1), np.uint8)
    draw_polygons(out, polygons, (int(low[0]), int(low[1])))
    return out.astype(bool), (int(low[1]), int(low[0]))


def checked_models(models, at_least_one: bool = False) -> tuple[PoseModel, ...]:
    """`models` as a tuple, each a `PoseModel` with its own name (TypeError / ValueError
    naming what is wrong); `at_least_one`: an empty set is an error too."""
    models = tuple(models)
    if at_least_one and not models:
        raise ValueError("models must name at least one PoseModel")
    for model in models:
        if not isinstance(model, PoseModel):
            raise TypeError(f"models must be PoseModel instances, got {type(model).__name__}")
    if len({m.name for m in models}) != len(models):
        raise ValueError(f"model names must be unique, got {[m.name for m in models]}")
    return models
