"""Where to stand: base poses along the table's edges, and a path round the table to one.

A PR2 grasps from the table's edge, facing it squarely, its base centre `STAND_OFFSET` from
the edge (as it stands at the start, its base's front under the top) and clear of the legs.
Standing poses are drawn along all four edges near the target and tried in order of
travel; between edges the base drives round the table on a ring `RING_OFFSET` out, far
enough that neither base nor the arms (out to ≈0.8 m from the base centre at `home`, above
the top) reach over the table, turning on the way. Poses are (x, y, yaw) in the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from transgrasp_env.scene.table import Table

STAND_OFFSET = 0.18  # m, base centre to the edge it faces (the start's is 0.30): the shoulders keep
# 0.1 m from the top
RING_OFFSET = 0.85  # m, base centre to the table's edges while driving round it
BASE_HALF_WIDTH = 0.335  # m: the base is a 0.67 m square
LEG_INSET = 0.05  # m from the top's corners to the legs' centres (`table.add_table`)
LEG_HALF = 0.025  # m
LEG_CLEARANCE = 0.03  # m kept between the base and a leg when standing
ALONG_OFFSETS = np.array([0.0, -0.1, 0.1, -0.2, 0.2, -0.3, 0.3, -0.4, 0.4])  # m along an edge
REACH = (0.25, 0.95)  # m, horizontal distance from the base centre a grasp may be tried at
EDGES = ("front", "left", "back", "right")  # counter-clockwise seen from above


@dataclass(frozen=True)
class Stand:
    """A base pose (world x, y in m; yaw in rad) facing one edge of the table."""

    x: float
    y: float
    yaw: float
    edge: str

    @property
    def pose(self) -> np.ndarray:
        """World 4×4 of the base frame standing here."""
        return base_pose(self.x, self.y, self.yaw)


def base_front(world_from_base: np.ndarray) -> float:
    """World x of the front face of a base whose pose is `world_from_base` (facing +x)."""
    return float(world_from_base[0, 3] + BASE_HALF_WIDTH / world_from_base[0, 0])


def base_pose(x: float, y: float, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    pose = np.eye(4)
    pose[:2, :2] = [[c, -s], [s, c]]
    pose[:2, 3] = x, y
    return pose


def _edge_frame(table: Table, edge: str, offset: float) -> tuple[np.ndarray, np.ndarray, float,
                                                                 float]:
    """(a point on the line `offset` out from `edge`, the direction along it, the yaw facing
    the table, the edge's half length)."""
    x0, x1 = table.front, table.front + table.depth
    half_w = table.width / 2
    if edge == "front":
        return np.array([x0 - offset, 0.0]), np.array([0.0, 1.0]), 0.0, half_w
    if edge == "back":
        return np.array([x1 + offset, 0.0]), np.array([0.0, 1.0]), np.pi, half_w
    mid = (x0 + x1) / 2
    if edge == "left":
        return np.array([mid, half_w + offset]), np.array([1.0, 0.0]), -np.pi / 2, table.depth / 2
    if edge == "right":
        return np.array([mid, -half_w - offset]), np.array([1.0, 0.0]), np.pi / 2, table.depth / 2
    raise ValueError(f"edge must be one of {EDGES}, got {edge!r}")


def standing_poses(table: Table, target_xy: np.ndarray) -> list[Stand]:
    """Every stand along the four edges from which `target_xy` lies within `REACH`, each
    facing its edge, the base clear of the legs."""
    target_xy = np.asarray(target_xy, dtype=float)[:2]
    stands = []
    for edge in EDGES:
        origin, along, yaw, _ = _edge_frame(table, edge, STAND_OFFSET)
        limit = along_limit(table, edge)
        centre = float((target_xy - origin) @ along)
        for offset in ALONG_OFFSETS:
            s = centre + offset
            if abs(s) > limit + 1e-9:
                continue
            xy = origin + s * along
            if REACH[0] <= np.linalg.norm(target_xy - xy) <= REACH[1]:
                stands.append(Stand(float(xy[0]), float(xy[1]), float(yaw), edge))
    return stands


def along_limit(table: Table, edge: str) -> float:
    """How far (m) from the middle of `edge` a base standing before it may be, clear of the legs."""
    half_length = _edge_frame(table, edge, STAND_OFFSET)[3]
    return half_length - LEG_INSET - LEG_HALF - LEG_CLEARANCE - BASE_HALF_WIDTH


def stand_at(table: Table, edge: str, along: float, offset: float = STAND_OFFSET) -> Stand:
    """The base facing `edge` squarely, its centre `offset` out from it and `along` m from
    the edge's middle (towards world +y on the front and back edges, +x on the sides;
    within `along_limit`)."""
    limit = along_limit(table, edge)
    if abs(along) > limit + 1e-9:
        raise ValueError(f"a base {along:+.2f} m along the {edge} edge would touch a leg "
                         f"(at most ±{limit:.2f} m)")
    if offset < STAND_OFFSET - 1e-9:
        raise ValueError(f"a base closer than {STAND_OFFSET} m to an edge (got {offset}) "
                         "would touch the table top")
    origin, direction, yaw, _ = _edge_frame(table, edge, offset)
    xy = origin + along * direction
    return Stand(float(xy[0]), float(xy[1]), float(yaw), edge)


def nearest_edge(table: Table, xy: np.ndarray) -> str:
    """The edge a base at `xy` stands before (the one its centre is nearest to)."""
    x, y = np.asarray(xy, dtype=float)[:2]
    distances = {"front": table.front - x, "back": x - table.front - table.depth,
                 "left": y - table.width / 2, "right": -table.width / 2 - y}
    return max(distances, key=distances.get)


def _ring_point(table: Table, edge: str, xy: np.ndarray) -> np.ndarray:
    """`xy` pushed straight out from `edge` onto the ring."""
    origin, along, _, _ = _edge_frame(table, edge, RING_OFFSET)
    return origin + float((np.asarray(xy)[:2] - origin) @ along) * along


def _corner(table: Table, a: str, b: str) -> np.ndarray:
    """The ring's corner between adjacent edges `a` and `b`."""
    x = table.front - RING_OFFSET if "front" in (a, b) else table.front + table.depth + RING_OFFSET
    y = table.width / 2 + RING_OFFSET if "left" in (a, b) else -table.width / 2 - RING_OFFSET
    return np.array([x, y])


def drive_path(table: Table, start: tuple[float, float, float], goal: Stand
               ) -> list[tuple[float, float, float]]:
    """Waypoints (x, y, yaw) from `start` to `goal`: along the edge if both face the same
    one; else out onto the ring, round the table the shorter way by its corners, turning
    to the goal's heading on the ring, and in to the goal."""
    x, y, yaw = start
    start_edge = nearest_edge(table, (x, y))
    points: list[tuple[float, float, float]] = [(x, y, yaw)]
    if start_edge == goal.edge:
        points.append((goal.x, goal.y, goal.yaw))
        return points
    i, j = EDGES.index(start_edge), EDGES.index(goal.edge)
    steps = (j - i) % 4
    order = [EDGES[(i + k) % 4] for k in range(steps + 1)] if steps <= 2 else \
        [EDGES[(i - k) % 4] for k in range(4 - steps + 1)]
    ring = [_ring_point(table, start_edge, (x, y))]
    ring += [_corner(table, a, b) for a, b in zip(order, order[1:])]
    ring.append(_ring_point(table, goal.edge, (goal.x, goal.y)))
    turn = float(np.angle(np.exp(1j * (goal.yaw - yaw))))  # the shorter way round
    lengths = np.r_[0.0, np.cumsum([np.linalg.norm(b - a) for a, b in zip(ring, ring[1:])])]
    for point, length in zip(ring, lengths):
        share = length / lengths[-1] if lengths[-1] > 0 else 1.0
        points.append((float(point[0]), float(point[1]), yaw + share * turn))
    points.append((goal.x, goal.y, yaw + turn))
    return points


def path_length(path: list[tuple[float, float, float]]) -> float:
    """Metres driven along `path` (turning costs as much as driving 0.3 m per radian)."""
    total = 0.0
    for (x0, y0, a0), (x1, y1, a1) in zip(path, path[1:]):
        total += float(np.hypot(x1 - x0, y1 - y0)) + 0.3 * abs(a1 - a0)
    return total
