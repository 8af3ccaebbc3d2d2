"""The perception-driven grasp policy: grasp what the head Kinect saw, nothing else.

From one `rgbd` observation — colour, depth, K, the camera's pose and the joints — it finds
the glass (`perception.detect` with the glass objects' models), recognises each and places
it (`perception.estimate_poses`), picks the target, and plans a taught grasp of it whose
corridor is clear of what it perceived: each recognised object as its model's cylinder,
everything else on the table (holes, readings above it) as the cylinder that bounds it.
The table it keeps clear of is the plane it fitted. It never reads `info`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception import DepthCompleter, Detector, ObjectEstimate, PoseModel, detect, estimate_poses
from perception.methods import checked_depth, checked_detection
from perception.detection import Detection, DetectionConfig, TablePlane, look_for
from perception.occupancy import Cylinder, occupied_cylinders
from transgrasp_env.control import (MAX_OBSTACLES, Choice, GraspPlan, GraspPlanner, Obstacle,
                                    PlanFailure, arms_for, base_front, path_length)
from transgrasp_env.envs import grasp_pose_action
from transgrasp_env.objects import THESIS_OBJECTS, Grasp, glass_pose_models, load_object
from transgrasp_env.scene import PlacedObject, Table

@dataclass(frozen=True)
class PerceivedPolicyConfig:
    """The perception policy's tuned numbers (tuned on grasp seeds 120000, 140000 and 160000),
    each with its reason."""

    table_thickness: float = 0.03  # m: the perceived top's thickness for the IK's clearance box
    table_margin: float = 0.01  # m the table is taken larger than its plane's inliers reach
    # (the Kinect loses readings along its edges); larger, and a plan made on it no longer
    # moves the arm as the env's execution on the real table does; plans are also checked
    # with the facing edge this much either way (the planner's table tolerance)
    exclusion_px: int = 5  # px round a recognised object's silhouette that are its own
    remembered_margin: float = 0.03  # m: an obstacle remembered this near the target is it
    image_border_px: int = 3  # px: a hull point this near the image's border is where the
    # view ends
    front_border_px: int = 10  # px: facing the table, its front edge this near the image's
    # bottom row may be where the view ends (glass near the edge, or its shadow, cuts the
    # plane's hull a few rows above the bottom)
    top_over_base: float = 0.04  # m: a front edge the Kinect does not see is taken this far
    # over the front of the base (a table top reaches over a PR2 standing at it)
    look_beyond: float = 0.85  # m from the base: where the Kinect misses glass, it drives
    # closer to look
    max_looks: int = 2  # drives to look again an episode at most: closer, then another side
    new_side: float = float(np.radians(60))  # rad: a look from another side faces at least
    # this far off every heading a view was taken from
    side_look_shifts: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)  # m a look from
    # another side moves its spot, until only a stand reaches it
    look_table_tolerance: float = 0.02  # m: a look must be out of reach from here with the
    # table's facing edge this much nearer or farther (else the env, on the real table,
    # grasps there)
    unseen_back: float = 0.25  # m: and reached from a stand with the back edge this much
    # farther (the view from the start ends 0.16 m short of it in the median); farther, and
    # no look from the back is sent for a target in the middle band
    look_height: float = 0.08  # m above the table: the point the head is asked to look at
    same_match: float = 0.05  # score: objects recognised as the target model this near the
    # best match are equally it (the nearest is grasped); worse ones are other glass
    tightened: tuple[tuple[float, float], ...] = ((0.003, 0.01), (0.003, 0.02), (0.003, 0.03))
    # (m narrower, m lower): where every grasp is blocked, each region's bounding cylinder
    # is taken so much smaller, step by step, and planned again (lone black or steel
    # distractors come out 2-3 mm wider and 0.8-3.2 cm taller, median per kind)
    detection: DetectionConfig = DetectionConfig()  # the detector's thresholds: those
    # tuned for the Kinect that makes the frames (`DetectionConfig.for_sensor`)

    def __post_init__(self) -> None:
        for name in ("table_thickness", "table_margin", "look_beyond", "unseen_back",
                     "look_height", "look_table_tolerance", "remembered_margin"):
            if not np.isfinite(getattr(self, name)) or getattr(self, name) < 0:
                raise ValueError(f"{name} must be a finite, non-negative number of metres, "
                                 f"got {getattr(self, name)!r}")
        if self.max_looks < 0:
            raise ValueError(f"max_looks must be non-negative, got {self.max_looks}")

    @property
    def max_actions(self) -> int:
        """grasp_pose actions an episode at most: the looks, two drives to a stand (the
        view from the first may show its grasp blocked), the grasp."""
        return self.max_looks + 3


MAX_ACTIONS = PerceivedPolicyConfig().max_actions


@dataclass(frozen=True)
class PerceivedObject:
    """A recognised glass object, in the world (the frame the base started in; odometry is
    exact in simulation) and the robot's base frame at the time it was seen."""

    model: str
    world_from_object: np.ndarray = field(repr=False)
    score: float
    estimate: ObjectEstimate = field(repr=False)
    base_from_object: np.ndarray = field(repr=False)

    @property
    def distance(self) -> float:
        """Horizontal distance from the robot's base centre to the object's axis (m)."""
        return float(np.hypot(*self.base_from_object[:2, 3]))


@dataclass(frozen=True)
class Perception:
    """What the policy made of one frame."""

    detection: Detection = field(repr=False)
    objects: tuple[PerceivedObject, ...]
    obstacles: tuple[Obstacle, ...]  # everything else on the table, world frame
    table: Table | None  # world frame
    back_seen: bool = False  # the table's far edge (world +x) lies inside the view


class PerceptionGraspPolicy:
    """Maps an `rgbd` observation of `TransGrasp/PR2GlassGrasp-v0` (`control_mode=
    "grasp_pose"`) to a `grasp_pose` action, or None when there is nothing it can grasp.

    `target`: "nearest" recognised glass object, or a model name (the object recognised as
    it best: the nearest of those within `config.same_match` of the best score; where that has no
    grasp, the others recognised as it, best match first). `models`: the glass objects
    that may be on the table (names or `PoseModel`s of library objects, whose taught
    grasps it uses). Where every grasp is blocked, the regions of holes and readings are
    planned round again at the bias they are read with (`config.tightened`). After each call
    `last_perception` holds what it saw and `last_plan` the plan, or the `PlanFailure` that
    says why there is none (`not_detected`,
    `unreachable`, `blocked`). `arm` and `base_motion` as the env's: with `base_motion`, a
    target nothing reaches clear from here is planned from a stand along the table; the env
    drives there and the next call, on the new view, perceives again and grasps
    (`last_choice.stand`: where it asked to go) — where the new view misses the target,
    where it was seen before.
    """

    def __init__(self, target: str = "nearest", models: Sequence[str | PoseModel] = THESIS_OBJECTS,
                 method: str = "ours", arm: str = "right", base_motion: bool = False,
                 config: PerceivedPolicyConfig | None = None,
                 completer: DepthCompleter | None = None,
                 detector: Detector | None = None) -> None:
        if config is not None and not isinstance(config, PerceivedPolicyConfig):
            raise TypeError(f"config must be a PerceivedPolicyConfig, got "
                            f"{type(config).__name__}")
        self.config = config or PerceivedPolicyConfig()
        if completer is not None and not callable(completer):
            raise TypeError(f"completer must be a perception.DepthCompleter, got "
                            f"{type(completer).__name__}")
        self.completer = completer  # where given, obstacles come from the completed depth
        if detector is not None and not callable(detector):
            raise TypeError(f"detector must be a perception.Detector, got "
                            f"{type(detector).__name__}")
        self.detector = detector  # where given, it finds the glass in place of the thesis method
        if not isinstance(target, str) or not target:
            raise ValueError(f"target must be 'nearest' or a model name, got {target!r}")
        self.models = tuple(m if isinstance(m, PoseModel) else glass_pose_models([m])[0]
                            for m in models)
        if target != "nearest" and target not in {m.name for m in self.models}:
            raise ValueError(f"target {target!r} is not among the models "
                             f"{[m.name for m in self.models]}")
        arms_for(arm)  # a clear error for an unknown arm setting
        self.target, self.method, self.arm, self.base_motion = target, method, arm, base_motion
        self.last_perception: Perception | None = None
        self.last_target: PerceivedObject | None = None  # the object it chose to grasp
        self.last_plan: GraspPlan | PlanFailure | None = None
        self.last_choice: Choice | None = None
        self.reset()

    def reset(self) -> None:
        """Forgets earlier views: call at each episode's start. With `base_motion` the policy
        remembers, within an episode, the obstacles and table it saw from where it stood
        before (the base pose is exact), as a robot that has walked round the table does."""
        self._seen_obstacles: list[Obstacle] = []
        self._seen_table: Table | None = None  # the box covering every view of the table
        self._back_seen = False  # whether one of those views showed its far edge
        self._seen_spots: list[tuple[float, float]] = []  # where it saw things on the table
        self._driven_for: PerceivedObject | None = None  # the target it last drove to grasp
        self.looks = 0  # drives to look again made this episode (at most `config.max_looks`)
        self.headings: list[float] = []  # the base headings of the views so far
        self.looking = False  # the last action drives closer to look, it grasps nothing

    def __call__(self, observation: dict, info: object = None) -> np.ndarray | None:
        del info  # what the robot sees is all it uses
        return self.act(self.perceive(observation), observation)

    @property
    def seen_table(self) -> Table | None:
        """With base motion, the table box covering every view of this episode."""
        return self._seen_table

    def act(self, perception: Perception, observation: dict) -> np.ndarray | None:
        """The action for `perception`, what it made of `observation`'s frame (`perceive`):
        a grasp, a drive to a stand or to look again, or None (`last_plan` says why)."""
        self.last_perception = perception
        self.last_target = self.last_choice = None
        self.looking = False
        choice = self._plan(perception, observation)
        self._driven_for = None
        if isinstance(choice, PlanFailure):
            self.last_plan = choice
            return None
        self.last_plan, self.last_choice = choice.plan, choice
        if choice.stand is not None and self.last_target is not None:  # to grasp it, or
            self._driven_for = self.last_target  # to see its neighbours from another side
        base_from_world = np.linalg.inv(np.asarray(observation["base_pose"], dtype=float))
        return grasp_pose_action(base_from_world @ choice.plan.grasp_pose,
                                 choice.plan.grasp.opening)

    # ------------------------------------------------------------------ perceiving
    def perceive(self, observation: dict) -> Perception:
        """Recognised glass, obstacles and the table, in the world, from one frame."""
        rgb = observation["rgb"]
        depth = np.where(observation["depth"] > 0, observation["depth"], np.nan).astype(np.float32)
        K = np.asarray(observation["camera_K"], dtype=float)
        base_from_camera = np.asarray(observation["camera_pose"], dtype=float)
        world_from_base = np.asarray(observation["base_pose"], dtype=float)
        world_from_camera = world_from_base @ base_from_camera
        if self.detector is None:
            detection = detect(rgb, depth, K, models=self.models, config=self.config.detection)
        else:
            detection = checked_detection(self.detector(rgb, depth, K), depth.shape,
                                          "the policy's detector")
        estimates = estimate_poses(rgb, depth, K, self.models, method=self.method,
                                   detection=detection)
        if self.target != "nearest" and all(e.model != self.target for e in estimates):
            looked = look_for(detection, K, self.models, self.target,  # glass hidden in glass
                              config=self.config.detection)
            if looked is not detection:
                detection = looked
                estimates = estimate_poses(rgb, depth, K, self.models, method=self.method,
                                           detection=detection)
        objects = tuple(PerceivedObject(e.model, world_from_camera @ e.camera_from_object,
                                        e.score, e, base_from_camera @ e.camera_from_object)
                        for e in estimates)
        plane = detection.table
        if plane is None:
            return Perception(detection, objects, (), None)
        accounted = np.zeros(depth.shape, bool)
        for estimate in estimates:
            accounted |= estimate.mask
        accounted = _grown(accounted, self.config.exclusion_px)
        seen = depth if self.completer is None else checked_depth(
            self.completer(rgb, depth, K), depth.shape, "the policy's completer")
        clutter = occupied_cylinders(seen, K, plane, accounted)
        obstacles = tuple(_to_world(c, world_from_camera) for c in clutter)
        table, back_seen = perceived_table(plane, world_from_camera, K, depth.shape,
                                           world_from_base, self.config)
        return Perception(detection, objects, obstacles, table, back_seen)

    # ------------------------------------------------------------------ planning
    def _look_again(self, perception: Perception, observation: dict) -> Choice | None:
        """Where the target was not found: a drive to look again. The first look goes
        closer to the farthest thing on the table it could not make out (a hole, a cluster
        of readings, another glass); a later one, or a first with nothing far, looks at the
        middle of all it has seen on the table from another side (`_look_from_another_side`)."""
        base = np.asarray(observation["base_pose"], dtype=float)
        spots = [(o.x, o.y) for o in perception.obstacles]
        spots += [tuple(o.world_from_object[:2, 3]) for o in perception.objects]
        self._seen_spots += spots
        far = [p for p in spots
               if np.hypot(p[0] - base[0, 3], p[1] - base[1, 3]) > self.config.look_beyond]
        if self.looks == 0 and far:
            x, y = max(far, key=lambda p: np.hypot(p[0] - base[0, 3], p[1] - base[1, 3]))
            towards = float(np.arctan2(y - base[1, 3], x - base[0, 3]))
            # from the robot, else across a side or the back edge
            return self._drive_to_look(perception, observation, [
                ((x, y), yaw, False) for yaw in (towards, np.pi / 2, -np.pi / 2, np.pi)])
        if not self._seen_spots:
            return None
        return self._look_from_another_side(perception, observation,
                                            np.mean(self._seen_spots, axis=0))

    def _look_from_another_side(self, perception: Perception, observation: dict,
                                spot: np.ndarray) -> Choice | None:
        """A drive to a stand facing the table from a side it has not looked from (at least
        `config.new_side` off each heading of its views) whose head looks at `spot`: glass hidden
        behind glass, or merged with it in the image, stands apart seen across the line it
        was seen along; a side it looked from would show the same. The spot is moved along a
        table axis towards that side until only a stand there
        reaches it (from here the env would grasp, not drive)."""
        x, y = spot
        return self._drive_to_look(perception, observation, [
            ((x - shift * np.cos(yaw), y - shift * np.sin(yaw)), yaw, True)
            for yaw in (0.0, np.pi / 2, -np.pi / 2, np.pi)
            if self._new_side(yaw) for shift in self.config.side_look_shifts])

    def _new_side(self, heading: float) -> bool:
        """Whether a stand facing `heading` looks from a side none of its views looked from."""
        return all(turn_between(heading, seen) >= self.config.new_side for seen in self.headings)

    def _drive_to_look(self, perception: Perception, observation: dict,
                       looks: list[tuple[tuple[float, float], float, bool]]) -> Choice | None:
        """The shortest of the drives the env would make, given a `grasp_pose` over each
        ((x, y), approach yaw, must face another side) spot, out of reach from here: it
        drives to the nearest stand that reaches it and turns the head onto it (the policy
        never grasps there). For each yaw, the first spot that drives."""
        base = np.asarray(observation["base_pose"], dtype=float)
        q = observation["joint_pos"]
        grasp = Grasp(name="look", height=self.config.look_height, opening=0.08)
        table = self._seen_table  # a view from a side does not show the front edge
        planner = GraspPlanner(table, self.arm, base_motion=True)
        choices: dict[float, Choice] = {}
        for (x, y), yaw, new_side in looks:
            if yaw in choices:
                continue
            point = np.array([x, y, table.height + self.config.look_height])
            pose = GraspPlanner.aim(point, float(yaw), np.radians(40))
            choice = planner.execution(base, q, grasp, pose, "look")
            if choice is None or choice.stand is None:  # no stand, or it would grasp there
                continue
            tolerance = self.config.look_table_tolerance
            if any(planner.facing_edge_moved(base, shift).execution(base, q, grasp, pose, "look")
                   for shift in (-tolerance, tolerance)):
                continue  # on the real table, an arm might reach it from here: no drive
            if not self._back_seen:  # the back edge may lie farther than it saw
                deeper = planner.on_table(_deeper(table, self.config.unseen_back)).execution(
                    base, q, grasp, pose, "look")
                if deeper is None or deeper.stand is None:
                    continue  # no stand might reach it there
            if not new_side or self._new_side(heading_of(choice.stand.pose)):
                choices[yaw] = choice
        if not choices:
            return None
        self.looks += 1
        self.looking = True
        return min(choices.values(), key=lambda c: path_length(list(c.path)))

    def _plan(self, perception: Perception, observation: dict) -> Choice | PlanFailure:
        self.headings.append(heading_of(np.asarray(observation["base_pose"], dtype=float)))
        if self.base_motion and perception.table is not None:  # the table of every view
            self._seen_table = _union(self._seen_table, perception.table)
            self._back_seen = self._back_seen or perception.back_seen
        table = self._seen_table if self.base_motion else perception.table
        candidates = [o for o in perception.objects
                      if self.target == "nearest" or o.model == self.target]
        if self.target != "nearest" and candidates:
            best = max(o.score for o in candidates)
            candidates = [o for o in candidates if o.score >= best - self.config.same_match]
        if not candidates and self._driven_for is not None and table is not None:
            # it drove for a target the new view misses (a thin tube seen side on, glass
            # behind glass): the target stands where it was seen, the base pose is exact
            candidates = [self._driven_for]
        if not candidates or table is None:
            if self.base_motion:  # what it saw on the way: a look elsewhere may not show it
                self._seen_obstacles += view_obstacles(perception)
            found = ", ".join(o.model for o in perception.objects) or "no glass"
            if self.base_motion and table is not None and self.looks < self.config.max_looks:
                look = self._look_again(perception, observation)
                if look is not None:
                    return look
            return PlanFailure(self.target, "not_detected", f"found {found}")
        first = min(candidates, key=lambda o: o.distance)
        seen_before = self._seen_obstacles
        choice = self._plan_for(first, perception, observation, table)
        seen_first = self._seen_obstacles
        if (isinstance(choice, PlanFailure) and choice.reason == "blocked" and self.base_motion
                and self.looks < self.config.max_looks):  # its neighbours, seen from another side
            look = self._look_from_another_side(perception, observation,
                                                first.world_from_object[:2, 3])
            if look is not None:
                return look
        if isinstance(choice, PlanFailure) and self.target != "nearest":
            # the next best recognised as it: the best match may be other glass taken for it
            others = sorted((o for o in perception.objects
                             if o.model == self.target and o is not first),
                            key=lambda o: -o.score)
            for other in others:
                self._seen_obstacles = seen_before
                alternative = self._plan_for(other, perception, observation, table)
                if not isinstance(alternative, PlanFailure):
                    return alternative
            self.last_target, self._seen_obstacles = first, seen_first
        if isinstance(choice, PlanFailure) and choice.reason == "blocked":
            self._seen_obstacles = seen_before  # the regions at their measured bias
            for tightened in self.config.tightened:
                tight = self._plan_for(first, perception, observation, table, tightened)
                if not isinstance(tight, PlanFailure):
                    return tight
                self._seen_obstacles = seen_before
            self.last_target, self._seen_obstacles = first, seen_first
        return choice

    def _plan_for(self, target: PerceivedObject, perception: Perception, observation: dict,
                  table: Table, tightened: tuple[float, float] = (0.0, 0.0)
                  ) -> Choice | PlanFailure:
        """A grasp of `target` clear of everything else perceived (with `base_motion`, and
        remembered; this view's regions of holes and readings `tightened`, m narrower and
        lower); sets `last_target`."""
        self.last_target = target
        definition = load_object(target.model)
        others = view_obstacles(perception, but=target, tightened=tightened)
        position = target.world_from_object[:2, 3]
        if self.base_motion:  # what earlier views showed, but the target itself
            clear = definition.profile.max_radius + self.config.remembered_margin

            def apart(o: Obstacle) -> bool:
                return bool(np.hypot(o.x - position[0], o.y - position[1]) > clear + o.radius)

            remembered = [o for o in self._seen_obstacles if apart(o)]
            if target is self._driven_for:  # what the new view made of the target instead
                others = [o for o in others if apart(o)]
            self._seen_obstacles = others + remembered
            others = self._seen_obstacles
        others = sorted(others, key=lambda o: np.hypot(o.x - position[0], o.y - position[1]))
        others = others[:MAX_OBSTACLES]  # the nearest ones are those a grasp can touch
        placed = PlacedObject(name=target.model, kind=target.model,
                              optical_class="glass", pose=target.world_from_object,
                              distance=target.distance, definition=definition)
        planner = GraspPlanner(table, self.arm, self.base_motion, self.config.table_margin)
        return planner.plan(observation["base_pose"], observation["joint_pos"], placed, others)


def heading_of(pose: np.ndarray) -> float:
    return float(np.arctan2(pose[1, 0], pose[0, 0]))


def turn_between(a: float, b: float) -> float:
    """The angle between two headings, in [0, π]."""
    return abs(float(np.angle(np.exp(1j * (a - b)))))


def _deeper(table: Table, by: float) -> Table:
    """`table` with its back edge `by` (m) farther away."""
    return dataclasses.replace(table, depth=table.depth + by)


def _union(a: Table | None, b: Table) -> Table:
    """The table box covering both views of it."""
    if a is None:
        return b
    front = min(a.front, b.front)
    return Table(height=(a.height + b.height) / 2, front=front,
                 depth=max(a.front + a.depth, b.front + b.depth) - front,
                 width=max(a.width, b.width), thickness=a.thickness)


def _grown(mask: np.ndarray, pixels: int) -> np.ndarray:
    size = 2 * pixels + 1
    return cv2.dilate(mask.astype(np.uint8), np.ones((size, size), np.uint8)) > 0


def _to_world(cylinder: Cylinder, world_from_camera: np.ndarray) -> Obstacle:
    foot = world_from_camera[:3, :3] @ cylinder.foot + world_from_camera[:3, 3]
    return Obstacle(float(foot[0]), float(foot[1]), cylinder.radius,
                    float(foot[2] + cylinder.height))


def view_obstacles(perception: Perception, but: PerceivedObject | None = None,
                    tightened: tuple[float, float] = (0.0, 0.0)) -> list[Obstacle]:
    """Everything one view showed on the table, `but` one recognised object, as obstacles;
    each region's bounding cylinder `tightened` (m narrower, m lower)."""
    narrower, lower = tightened
    regions = [dataclasses.replace(o, radius=max(o.radius - narrower, 0.0), top=o.top - lower)
               for o in perception.obstacles]
    return [_model_obstacle(o, load_object(o.model)) for o in perception.objects
            if o is not but] + regions


def _model_obstacle(seen: PerceivedObject, definition) -> Obstacle:
    x, y, z = seen.world_from_object[:3, 3]
    return Obstacle(float(x), float(y), definition.profile.max_radius,
                    float(z + definition.profile.height))


def perceived_table(plane: TablePlane, world_from_camera: np.ndarray, K: np.ndarray,
           image_shape: tuple[int, int], world_from_base: np.ndarray,
           config: PerceivedPolicyConfig) -> tuple[Table | None, bool]:
    """The table as the plane fitted to it shows it: its height, and the box round its
    inlier hull grown by `config.table_margin` (symmetric about the axis the robot started on
    before it, as `Table` is), in the world; and whether its far edge was in view (no hull
    point there at the image's border). Where the hull's front runs along the image's
    bottom, the front edge lies out of view: facing the table, the robot takes it
    `config.top_over_base` over its base's front."""
    hull = plane.hull.reshape(-1, 2).astype(float)
    origin = -plane.offset * plane.normal  # the plane's point nearest the camera
    points = origin + hull @ plane.basis
    in_world = points @ world_from_camera[:3, :3].T + world_from_camera[:3, 3]
    height = float(np.median(in_world[:, 2]))
    front = Table.nearest_front_at(float(in_world[:, 0].min()) - config.table_margin)
    pixels = (points @ K.T)[:, :2] / points[:, 2:]
    rows = pixels[:, 1]
    at_border = ((pixels < config.image_border_px)
                 | (pixels > np.array(image_shape[::-1]) - 1 - config.image_border_px)).any(axis=1)
    back_seen = not at_border[in_world[:, 0] >= in_world[:, 0].max() - 0.01].any()
    nearest = in_world[:, 0] <= in_world[:, 0].min() + 0.01
    facing = world_from_base[0, 0] > np.cos(np.radians(30))  # the base looks along +x
    if facing and np.any(rows[nearest] >= image_shape[0] - 1 - config.front_border_px):
        front = min(front, base_front(world_from_base) - config.top_over_base)
    depth = float(in_world[:, 0].max()) + config.table_margin - front
    width = 2.0 * (float(np.abs(in_world[:, 1]).max()) + config.table_margin)
    if depth <= 0 or width <= 0 or height <= 0:
        return None, False
    return (Table(height=height, front=front, depth=depth, width=width,
                  thickness=config.table_thickness), back_seen)
