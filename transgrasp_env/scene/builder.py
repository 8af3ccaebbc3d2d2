"""Seeded scenes: the PR2, a lab table, and glassware and distractors standing on it."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import mujoco
import numpy as np

from transgrasp_env.camera import camera_intrinsics, camera_pose_optical, project_points
from transgrasp_env.errors import PlacementError, SceneError
from transgrasp_env.objects import (OPTICAL_CLASSES, THESIS_OBJECTS, ObjectDefinition,
                                    check_unique_names, list_objects, load_object)
from transgrasp_env.poses import pose_matrix
from transgrasp_env.pr2.head import look_at
from transgrasp_env.pr2.model import bare_pr2, load_pr2_spec
from transgrasp_env.pr2.names import HEAD_CAMERA, HOME_KEYFRAME
from transgrasp_env.scene.lighting import Lamp, add_lamp, draw_lamps
from transgrasp_env.scene.object_bodies import add_object_assets, add_object_body
from transgrasp_env.scene.placement import Spot, sample_spots
from transgrasp_env.scene.table import Table, TableLook, add_table

# m: where an object's base starts, against the top: the depth MuJoCo's soft contact holds
# it at under its weight, so that it is at rest (and asleep) within a few steps
START_HEIGHT = -0.00011
IMAGE_MARGIN = 8  # px: every object must lie this far inside the head camera's image
DISTRACTOR_CLASSES = ("absorber", "specular", "diffuse")
ROBOT_ABSORBER_MATERIALS = ("pr2_black",)  # dark parts a Kinect reads as holes

ObjectSource = str | Path | ObjectDefinition


@dataclass(frozen=True)
class PlacedObject:
    """One object of a scene, as placed (its pose when the scene starts; `moved_to` gives it
    where it stands later, as a sensor frame's ground truth holds it)."""

    name: str
    kind: str
    optical_class: str
    pose: np.ndarray = field(repr=False)
    distance: float
    definition: ObjectDefinition = field(repr=False)

    @property
    def position(self) -> np.ndarray:
        return self.pose[:3, 3]

    def moved_to(self, pose: np.ndarray) -> PlacedObject:
        """The same object standing at `pose` (world 4×4): as a sensor frame sees it later."""
        return dataclasses.replace(self, pose=np.asarray(pose, dtype=float),
                                   distance=float(np.hypot(*np.asarray(pose)[:2, 3])))


@dataclass(frozen=True)
class Scene:
    """A compiled scene and what is in it. Start it with `reset(data)`."""

    model: mujoco.MjModel = field(repr=False)
    seed: int
    objects: tuple[PlacedObject, ...]
    table: Table
    geom_optical_class: tuple[str, ...] = field(repr=False)
    geom_object: np.ndarray = field(repr=False)  # per geom: index into objects, −1 if none

    def object(self, name: str) -> PlacedObject:
        for placed in self.objects:
            if placed.name == name:
                return placed
        raise KeyError(f"no object {name!r} in this scene; it has {[o.name for o in self.objects]}")

    def reset(self, data: mujoco.MjData) -> None:
        """Puts `data` at the scene's start: robot at home, head on the objects, objects placed."""
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key(HOME_KEYFRAME).id)
        mujoco.mj_forward(self.model, data)

    def settle(self, data: mujoco.MjData, limit: float = 1.0) -> None:
        """Steps the physics, the robot holding its pose, until every object sleeps (at
        most `limit` s simulated; never, in a model whose objects cannot sleep)."""
        if not self.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP:
            return  # objects never sleep: nothing tells when they are at rest
        bodies = np.array([self.model.body(o.name).id for o in self.objects])
        for _ in range(round(limit / self.model.opt.timestep)):
            if not data.body_awake[bodies].any():
                return
            mujoco.mj_step(self.model, data)


def _definition(source: ObjectSource) -> ObjectDefinition:
    return source if isinstance(source, ObjectDefinition) else load_object(source)


@dataclass(frozen=True)
class _LayoutView:
    """What the layout search needs of the bare PR2's head camera, looked up once a process:
    two MjData to reuse, the home keyframe, the camera and its intrinsics."""

    data: mujoco.MjData
    scratch: mujoco.MjData
    home: int
    camera: int
    size: tuple[int, int]
    K: np.ndarray
    head_adr: tuple[int, int]  # pan, tilt qpos addresses


@cache
def _layout_view() -> _LayoutView:
    model = bare_pr2()
    camera = model.camera(HEAD_CAMERA).id
    width, height = (int(v) for v in model.cam_resolution[camera])
    head_adr = (int(model.joint("head_pan_joint").qposadr[0]),
                int(model.joint("head_tilt_joint").qposadr[0]))
    return _LayoutView(mujoco.MjData(model), mujoco.MjData(model), model.key(HOME_KEYFRAME).id,
                       camera, (width, height), camera_intrinsics(model, camera, width, height),
                       head_adr)


def _head_aim(centre: np.ndarray) -> tuple[np.ndarray, tuple[float, float]]:
    """Home qpos of the bare PR2 with the head turned onto `centre`, and the head angles."""
    model, view = bare_pr2(), _layout_view()
    data = view.data
    mujoco.mj_resetDataKeyframe(model, data, view.home)
    angles = look_at(model, data, centre, scratch=view.scratch)
    data.qpos[list(view.head_adr)] = angles
    return data.qpos.copy(), angles


_RIM = np.stack([np.cos(np.linspace(0, 2 * np.pi, 12, endpoint=False)),
                 np.sin(np.linspace(0, 2 * np.pi, 12, endpoint=False))], axis=1)


def _all_in_view(spots: list[Spot], heights: list[float], table: Table, robot_qpos: np.ndarray
                 ) -> bool:
    """Whether every object's bottom and top rims project inside the head camera's image."""
    model, view = bare_pr2(), _layout_view()
    data = view.data
    data.qpos[:] = robot_qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    width, height = view.size
    pose = camera_pose_optical(model, data, view.camera)
    # per object its bottom rim, then its top rim: 12 points each
    points = np.empty((len(spots), 2, len(_RIM), 3))
    for i, (spot, object_height) in enumerate(zip(spots, heights)):
        points[i, :, :, :2] = _RIM * spot.radius + spot.xy
        points[i, 0, :, 2] = table.height + 0.0
        points[i, 1, :, 2] = table.height + object_height
    with np.errstate(divide="ignore", invalid="ignore"):
        pixels, depth = project_points(points.reshape(-1, 3), view.K, pose)
    return not (np.any(depth <= 0) or np.any(pixels < IMAGE_MARGIN)
                or np.any(pixels[:, 0] > width - IMAGE_MARGIN)
                or np.any(pixels[:, 1] > height - IMAGE_MARGIN))


def _choose_distractors(count: int, rng: np.random.Generator) -> list[ObjectDefinition]:
    pool = [name for cls in DISTRACTOR_CLASSES for name in list_objects(cls)]
    if count > len(pool):
        raise SceneError(f"n_distractors={count}, but the library holds only {len(pool)} distractors")
    return [load_object(name) for name in rng.choice(pool, size=count, replace=False)]


def _geom_tables(model: mujoco.MjModel, placed: list[PlacedObject]) -> tuple[tuple[str, ...], np.ndarray]:
    index = {o.name: i for i, o in enumerate(placed)}
    absorber_materials = [m for m in (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, name)
                                      for name in ROBOT_ABSORBER_MATERIALS) if m >= 0]
    body_owner = [index.get(model.body(b).name, -1) for b in range(model.nbody)]
    owners = np.array([body_owner[b] for b in model.geom_bodyid], dtype=int)
    absorbing = np.isin(model.geom_matid, absorber_materials)
    classes = tuple(placed[owner].optical_class if owner >= 0
                    else "absorber" if absorber else "diffuse"
                    for owner, absorber in zip(owners.tolist(), absorbing.tolist()))
    return classes, owners


def _checked_range(name: str, value: tuple[float, float]) -> tuple[float, float]:
    near, far = value
    if not 0 < near < far:
        raise SceneError(f"{name} must be (near, far) with 0 < near < far, got {value}")
    return float(near), float(far)


@dataclass(frozen=True)
class Layout:
    """What a seed draws for a scene before anything is compiled: the objects (with their
    names in the scene), where each stands, the head's aim, the table's look, the lamps."""

    seed: int
    definitions: tuple[ObjectDefinition, ...]
    names: tuple[str, ...]
    spots: tuple[Spot, ...]
    robot_qpos: np.ndarray = field(repr=False)
    look: TableLook = field(repr=False)
    lamps: tuple[Lamp, ...] = field(repr=False)
    table: Table = Table()

    def placed(self) -> list[PlacedObject]:
        out = []
        for defn, name, spot in zip(self.definitions, self.names, self.spots):
            position = np.array([*spot.xy, self.table.height + START_HEIGHT])
            pose = pose_matrix(position, spot.rotation.as_matrix())
            out.append(PlacedObject(name=name, kind=defn.name, optical_class=defn.optical_class,
                                    pose=pose, distance=spot.distance, definition=defn))
        return out

    def object_qpos(self) -> np.ndarray:
        """The objects' free-joint qpos (position, then w-first quaternion), in order."""
        out = []
        for spot in self.spots:
            quat_xyzw = spot.rotation.as_quat()
            out += [*spot.xy, self.table.height + START_HEIGHT, quat_xyzw[3], *quat_xyzw[:3]]
        return np.array(out)


def instance_names(definitions: Sequence[ObjectDefinition]) -> tuple[str, ...]:
    """Scene names: an object's kind, or kind_1, kind_2 … where a kind is there more than once."""
    counts: dict[str, int] = {}
    for defn in definitions:
        counts[defn.name] = counts.get(defn.name, 0) + 1
    seen: dict[str, int] = {}
    names = []
    for defn in definitions:
        seen[defn.name] = seen.get(defn.name, 0) + 1
        names.append(defn.name if counts[defn.name] == 1 else f"{defn.name}_{seen[defn.name]}")
    return tuple(names)


def draw_layout(seed: int, objects: Sequence[ObjectSource] = THESIS_OBJECTS,
                n_distractors: int = 3, distractors: Sequence[ObjectSource] | None = None,
                distance_range: tuple[float, float] = (0.45, 1.0), table: Table = Table(),
                attempts: int = 50,
                object_ranges: Mapping[str, tuple[float, float]] | None = None) -> Layout:
    """Everything `build_scene` draws from `seed` (its arguments), compiling nothing."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SceneError(f"seed must be a non-negative integer, got {seed!r}")
    near, far = _checked_range("distance_range", distance_range)
    rng = np.random.default_rng(seed)
    chosen = [_definition(o) for o in objects]
    chosen += ([_definition(o) for o in distractors] if distractors is not None
               else _choose_distractors(n_distractors, rng))
    if not chosen:
        raise SceneError("a scene needs at least one object")
    check_unique_names(chosen)
    own = {name: _checked_range(f"object_ranges[{name!r}]", value)
           for name, value in (object_ranges or {}).items()}
    unknown = set(own) - {d.name for d in chosen}
    if unknown:
        raise SceneError(f"object_ranges names {sorted(unknown)}, which the scene does not hold: "
                         f"{[d.name for d in chosen]}")
    ranges = [own.get(d.name, (near, far)) for d in chosen]
    radii = [d.profile.max_radius for d in chosen]
    heights = [d.profile.height for d in chosen]
    for _ in range(attempts):
        spots = sample_spots(radii, ranges, table, rng)
        if spots is None:
            continue
        centre = np.array([*np.mean([s.xy for s in spots], axis=0),
                           table.height + 0.5 * float(np.mean(heights))])
        robot_qpos, _ = _head_aim(centre)
        if _all_in_view(spots, heights, table, robot_qpos):
            break
    else:
        raise PlacementError(
            f"could not place {len(chosen)} objects at {near}-{far} m from the robot, apart and "
            f"in the head camera's view, in {attempts} attempts: use fewer objects or a wider "
            "distance_range")
    look = TableLook.draw(rng)
    lamps = tuple(draw_lamps(table.centre, rng))
    return Layout(seed=int(seed), definitions=tuple(chosen), names=instance_names(chosen),
                  spots=tuple(spots), robot_qpos=robot_qpos, look=look, lamps=lamps,
                  table=table)


def build_scene(seed: int, objects: Sequence[ObjectSource] = THESIS_OBJECTS,
                n_distractors: int = 3, distractors: Sequence[ObjectSource] | None = None,
                distance_range: tuple[float, float] = (0.45, 1.0), table: Table = Table(),
                attempts: int = 50, object_ranges: Mapping[str, tuple[float, float]] | None = None
                ) -> Scene:
    """Builds and compiles a seeded scene; the same arguments give the same scene.

    `objects` are placed first, then `distractors` (or `n_distractors` drawn from the
    library's non-glass objects). Each stands upright at a horizontal distance within
    `distance_range` (m) of the robot's centre — or within its own range in
    `object_ranges` (by object name) — none overlapping, all inside the head camera's view
    once the head is turned onto them. Table colour, grain and lighting are drawn from the
    seed too.
    """
    layout = draw_layout(seed, objects, n_distractors, distractors, distance_range, table,
                         attempts, object_ranges)
    spec = load_pr2_spec()
    spec.modelname = f"transgrasp scene {seed}"
    add_table(spec, table, layout.look)
    for index, lamp in enumerate(layout.lamps):
        add_lamp(spec, index, lamp)
    for defn in {d.name: d for d in layout.definitions}.values():
        add_object_assets(spec, defn)
    placed = layout.placed()
    for defn, spot, obj in zip(layout.definitions, layout.spots, placed):
        add_object_body(spec, defn, obj.name, obj.position, spot.yaw)
    set_home(spec, layout.robot_qpos, layout.object_qpos())
    model = spec.compile()
    classes, owners = _geom_tables(model, placed)
    assert set(classes) <= set(OPTICAL_CLASSES)
    return Scene(model=model, seed=int(seed), objects=tuple(placed), table=table,
                 geom_optical_class=classes, geom_object=owners)


def set_home(spec: mujoco.MjSpec, robot_qpos: np.ndarray, object_qpos: np.ndarray) -> None:
    """The `home` keyframe: the robot (head aimed) and the objects where they stand."""
    home = spec.key(HOME_KEYFRAME)
    home.qpos = np.concatenate([robot_qpos, object_qpos])
    ctrl = np.array(home.ctrl)
    actuators = [actuator.name for actuator in spec.actuators]  # compiled in this order
    bare = bare_pr2()  # the robot's qpos comes first in the scene too
    for joint in ("head_pan_joint", "head_tilt_joint"):
        ctrl[actuators.index(joint.removesuffix("_joint"))] = robot_qpos[
            bare.joint(joint).qposadr[0]]
    home.ctrl = ctrl
