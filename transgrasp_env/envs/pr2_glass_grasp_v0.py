"""`TransGrasp/PR2GlassGrasp-v0`: a PR2 before a table of glassware, seen through its head Kinect.

## Description

A simulated PR2 stands before a lab table of glassware (the thesis's five objects by
default) and opaque distractors, placed from a seed. It sees the table through its head
Kinect, whose depth has holes where glass, dark and shiny things are — as a real Kinect's
has. The task: pick up the *target* glass object (by default the nearest one) with the
right arm (or the left, or whichever reaches: `arm`). By default the base stands where it
starts, as in the thesis; with `base_motion=True` it drives round the table.

Each `reset` draws a new scene from the env's random stream and writes it into one
compiled model (a pool of bodies for every object the options can draw, those out of the
scene parked under the floor): no recompiling, no new renderers, a few ms. The scene of a
reset is `build_scene(info["scene_seed"], **options)`'s: the same objects where that
places them, standing at the depth MuJoCo's soft contact holds them at. They then settle
(≈ 0.13 s simulated, < 0.01 mm) until MuJoCo puts them to sleep: an episode starts with
the scene at rest, as a robot finds it. An env that
renders nothing (`obs_mode="state"`, no `render_mode`) leaves the table top's texture as
it was: render `env.unwrapped.scene.model` yourself only from an env that renders.

## Action space

| `control_mode` | shape | bounds | meaning |
| --- | --- | --- | --- |
| `"ee_delta"` (default) | (7,) float32 | [-1, 1] | `[dx, dy, dz]` × 0.01 m, `[rx, ry, rz]` × 0.05 rad (rotation vector, world/base axes) of the tool frame's target, and the gripper: −1 closed … +1 fully open (≈0.092 m). Solved by the mink differential IK (torso + arm, joint/velocity limits, table clearance) each step. |
| `"joint_pos"` | (9,) float32 | joint ranges; opening [0, ≈0.092] | position targets for `torso_lift_joint` (m), the 7 arm joints shoulder → wrist (rad), and the gripper opening (m) |
| `"base_ee_delta"` | (10,) float32 | [-1, 1] | the base's velocity in its own frame — `[vx, vy]` × 0.5 m/s, `ω` × 1.0 rad/s, reached at ≤ 1 m/s², 1 rad/s² — then the 7 of `ee_delta`, the tool target held in the base frame (it rides along as the base drives) |
| `"grasp_pose"` | (7,) float32 | x [0, 2], y [-1.5, 1.5], z [0, 2] m; rotvec [-π, π]; opening [0, ≈0.092] m | one grasp: tool-frame position + rotation vector in the robot's base frame, and the pre-grasp opening. The step runs the whole above → pre-grasp → approach → close → lift → hold sequence (a few simulated seconds). `grasp_pose_action(pose_4x4, opening)` builds one. With `arm="auto"` the arm that reaches it grasps (nearer shoulder first). With `base_motion=True`, a grasp no arm reaches from where the base stands drives the base to the nearest stand (in travel) along the table's edges from which one does, round the table if need be, turns the head onto it and ends the step there (`info["grasp"]["stage"] == "drove"`): the next action, from the new view, grasps. |

Bad actions: a wrong shape or a NaN/inf entry raises `InvalidAction` (a `ValueError`);
values outside the Box are clipped to it (the Gymnasium convention).

## Observation space

A `Dict`. Poses are 4×4 homogeneous transforms (float64) in the robot's base frame
(`base_footprint`, on the floor under the base's centre; it starts at MuJoCo's world
origin and moves with the base), except `base_pose`.

| key | shape, dtype | modes | meaning |
| --- | --- | --- | --- |
| `rgb` | (H, W, 3) uint8 | rgbd | head Kinect colour |
| `depth` | (H, W) float32, [0, max_range] | rgbd | head Kinect depth in metres, 0.0 = no reading (holes, out of range) |
| `joint_pos` | (29,) float64 | all | robot joint positions (rad / m), MuJoCo order: base x, y, yaw, torso, head pan, tilt, laser tilt, right arm (7), right fingers (4), left arm (7), left fingers (4) |
| `joint_vel` | (29,) float64 | all | robot joint velocities |
| `gripper_opening` | (1,) float64, [0, ≈0.092] | all | distance between the controlled gripper's pads (m) |
| `tool_pose` | (4, 4) float64 | all | the controlled gripper's tool frame (x = approach, y = across the fingers) |
| `camera_K` | (3, 3) float64 | all | head Kinect intrinsics at H×W |
| `camera_pose` | (4, 4) float64 | all | head Kinect pose, ROS optical frame (x right, y down, z ahead) |
| `base_pose` | (4, 4) float64 | all | the base frame in the world (exact: the simulation's odometry has no drift) |
| `object_poses` | (N, 4, 4) float64 | state | every object's pose (bottom centre, z up), in scene order |
| `target_pose` | (4, 4) float64 | state | the target object's pose |

`obs_mode="rgbd"` holds nothing privileged: what a perception-driven policy needs. `"state"`
adds the object poses and renders nothing.

## Info (privileged ground truth — for evaluation and oracles, not for policies)

| key | meaning |
| --- | --- |
| `is_success`, `broken` | see Rewards; `broken_objects`: names of the glass squeezed beyond its break force |
| `target`, `target_index` | the target object's name and index into the object tuples |
| `object_names`, `object_kinds`, `optical_classes` | per object: scene name, library name, `glass` / `absorber` / `specular` / `diffuse` |
| `object_poses` | (N, 4, 4) base-frame poses |
| `object_ids` | rgbd only: (H, W) int16, index of the object seen at each pixel, −1 = none |
| `lift_height`, `pad_forces` | target's bottom above the table (m); the controlled pads' squeeze on it (N): each pad's net contact force along its face normal |
| `scene_seed` | the seed the scene was built from |
| `base_pose` | the base frame in the world (as the observation's) |
| `drive` | grasp_pose with base motion, after a drive: `path` (world x, y, yaw waypoints), `duration` (s), `table_contact_steps` (control steps on which the robot touched the table: 0 on a clean drive), `base_pose` |
| `grasp` | grasp_pose only: the sequence's outcome (`attempted`, `success`, `stage`, `reason`, `detail`, `broken`, `peak_squeeze`, `knocked_over`, `duration`, `arm`) |
| `frames` | with `reset(options={"record_frames": True})` and `render_mode="rgb_array"`: rendered frames of the step, one per control step (40 ms) |

## Rewards

`reward_type="sparse"` (default): 1.0 on the step the target is lifted, else 0.0.
Success: the target's bottom ≥ 0.10 m above the table, both pads of the controlled gripper
pressing on it (> 0.1 N each), and no glass broken. `reward_type="dense"`:
`−d + 0.5·touch + 2·touch·min(h / 0.10, 1) + 10·success − 10·broken`, where `d` is the
tool frame's distance (m) to the target's first taught grasp point, `touch` = both pads
press on the target, `h` its lift height (m).

## Episode end

`terminated`: success, or a glass object broken (a pad pressing beyond the object's break
force, checked after every 10 ms physics step). `truncated`: `max_episode_steps=250`
(10 s at the 25 Hz control rate) from the registration. In `grasp_pose` mode a failed
attempt does not end the episode; the next action tries again from where the arm is.

## Arguments

| kwarg | default | meaning |
| --- | --- | --- |
| `objects` | the thesis's five | glassware names or `.toml` object files |
| `n_distractors` / `distractors` | 3 / None | number of opaque distractors drawn from the library, or a list of them |
| `distance_range` | (0.45, 1.0) | objects' horizontal distance from the robot (m) |
| `object_ranges` | None | distance ranges of single objects, by name, overriding `distance_range` (e.g. `{"beaker_250ml": (0.35, 0.5)}`) |
| `target` | `"nearest"` | `"nearest"` glass object, `"random"` glass object (from the env's RNG), or an object name |
| `obs_mode` | `"rgbd"` | `"rgbd"` or `"state"` |
| `control_mode` | `"ee_delta"` | `"ee_delta"`, `"base_ee_delta"`, `"joint_pos"` or `"grasp_pose"` |
| `arm` | `"right"` | the arm controlled: `"right"`, `"left"`, or (grasp_pose) `"auto"` |
| `base_motion` | False | grasp_pose: drive the base where a grasp needs it (see Action space); base_ee_delta drives it anyway. False keeps the thesis's fixed base |
| `reward_type` | `"sparse"` | `"sparse"` or `"dense"` |
| `width`, `height` | 640, 480 | head Kinect image size (4:3) |
| `kinect_config` | defaults | a `KinectConfig` or a dict of its fields: the sensor-model switches (`{"ideal": True}` switches every effect off; `{"model": "raytraced"}` ray-traces the Kinect with Mitsuba 3, the `raytrace` extra) |
| `render_mode` | None | `"rgb_array"` / `"depth_array"` (an outside camera, `render_camera`; depth in metres), `"human"` (`mujoco.viewer`; without a display it warns once and shows nothing) |
| `render_width`, `render_height` | 640, 480 | size of rendered frames |
| `render_camera` | `"overview"` | the scene camera `rgb_array` / `depth_array` render from (`"grasp_view"`: from the robot's front left, where the right gripper is seen reaching the glass) |
| `reconfigure_every` | None | every K-th reset compiles a fresh scene pool (new model, new renderers); None: the one pool serves every reset |

`reset(options=...)`: `scene_seed` (build that scene instead of drawing one; a seed whose
objects cannot be placed raises `PlacementError`, a drawn one is drawn again), `target`
(override the kwarg for this episode), `record_frames` (see Info).

Seeding: `reset(seed=s)` seeds the env's `np_random`; the scene seed, the target draw
and the sensor's noise all come from it, so equal seeds give bit-identical episodes on one
machine and set of package versions (across CPUs, MuJoCo's and the renderer's last bits may
differ: see docs/performance.md, Reproducibility).
Renderers are created on first use, live across resets (up to a reconfiguring one) and
are freed by `close()`. An env pickles in any mode, mid-episode: its renderers are made
again on first use and the copy goes on as the original. `gymnasium.make_vec` works in
`"sync"` and `"async"` mode; for async pass `vector_kwargs={"context": "spawn"}`: an EGL
context cannot cross a `fork`, and a forked worker whose parent had rendered raises
`RenderingError` saying so (it would hang).

## Version history

* v0: initial release (base motion, either arm and `base_ee_delta` added before release) (25 Hz control, 4 physics steps of 10 ms a control step; objects
  settled at reset; not yet published, so these changes before release kept the version).
* v1: a dense reward in [−1, 0] a step with knocking an object over a failure that ends the
  episode (below); everything else, v0 included, unchanged.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from transgrasp_env.camera import MUJOCO_TO_OPTICAL, camera_intrinsics
from transgrasp_env.control import evaluate
from transgrasp_env.control.grasp_success import HELD_FORCE, LIFTED
from transgrasp_env.control.gripper import pad_geom_names
from transgrasp_env.control.pad_squeeze import PadSqueeze
from transgrasp_env.data_pickle import data_from_state, data_state
from transgrasp_env.envs.control_modes import CONTROL_MODES, ControlMode
from transgrasp_env.errors import PlacementError, TransGraspError
from transgrasp_env.objects import THESIS_OBJECTS
from transgrasp_env.poses import pose_matrix
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.pr2.names import BASE_BODY, HEAD_CAMERA, tool_frame
from transgrasp_env.render_fork_guard import check_can_render
from transgrasp_env.scene import Scene, build_scene
from transgrasp_env.scene.pool import PoolError, ScenePool
from transgrasp_env.sensors import KinectConfig, KinectSensor

RENDER_CAMERAS = ("overview", "grasp_view")  # the outside cameras of assets/pr2/scene.xml
SCENE_DRAWS = 20  # scene seeds drawn at a reset before giving up on the scene options
SETTLE_LIMIT = 1.0  # s of simulated time at most for the objects to come to rest at reset
CONTROL_DT = 0.04  # s: 25 Hz, 4 physics steps of 10 ms
OBS_MODES = ("rgbd", "state")
REWARD_TYPES = ("sparse", "dense")
SIDES = ("right", "left")  # pad forces per object: right arm's two pads, then the left's
ARMS = (*SIDES, "auto")
_OPTICAL_SIGNS = np.diag(MUJOCO_TO_OPTICAL).copy()  # camera pose columns, MuJoCo -> optical


class InvalidAction(TransGraspError, ValueError):
    """An action of the wrong shape, or with NaN / infinite entries."""


class PR2GlassGraspEnv(gym.Env):
    __doc__ = __doc__

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 25}

    def __init__(self, objects: Sequence[str] = THESIS_OBJECTS, n_distractors: int = 3,
                 distractors: Sequence[str] | None = None,
                 distance_range: tuple[float, float] = (0.45, 1.0),
                 object_ranges: Mapping[str, tuple[float, float]] | None = None,
                 target: str = "nearest",
                 obs_mode: str = "rgbd", control_mode: str = "ee_delta",
                 reward_type: str = "sparse", width: int = 640, height: int = 480,
                 kinect_config: KinectConfig | Mapping[str, Any] | None = None,
                 render_mode: str | None = None, render_width: int = 640,
                 render_height: int = 480, render_camera: str = "overview",
                 reconfigure_every: int | None = None, arm: str = "right",
                 base_motion: bool = False) -> None:
        _check_choices(obs_mode, control_mode, reward_type, render_mode, target,
                       {"width": width, "height": height, "render_width": render_width,
                        "render_height": render_height}, self.metadata["render_modes"])
        kinect_config = _kinect_config(kinect_config)
        self.scene_options = dict(objects=tuple(objects), n_distractors=int(n_distractors),
                                  distractors=None if distractors is None else tuple(distractors),
                                  distance_range=(float(distance_range[0]),
                                                  float(distance_range[1])),
                                  object_ranges=None if object_ranges is None else
                                  {name: (float(r[0]), float(r[1]))
                                   for name, r in object_ranges.items()})
        self.target_rule = target
        self.obs_mode, self.reward_type = obs_mode, reward_type
        self.width, self.height = int(width), int(height)
        self.kinect_config = kinect_config
        self.render_mode = render_mode
        # whether anything renders the scene: else a reset leaves the table top's texels be
        self._renders = obs_mode == "rgbd" or render_mode is not None
        self.render_width, self.render_height = int(render_width), int(render_height)
        if render_camera not in RENDER_CAMERAS:
            raise ValueError(f"render_camera must be one of {RENDER_CAMERAS}, got {render_camera!r}")
        self.render_camera = render_camera
        if reconfigure_every is not None and (not isinstance(reconfigure_every, (int, np.integer))
                                              or isinstance(reconfigure_every, bool)
                                              or reconfigure_every < 1):
            raise ValueError(f"reconfigure_every must be None or a positive integer, got "
                             f"{reconfigure_every!r}")
        self.reconfigure_every = reconfigure_every
        self.control_dt = CONTROL_DT
        if arm not in ARMS:
            raise ValueError(f"arm must be one of {ARMS}, got {arm!r}")
        if not isinstance(base_motion, (bool, np.bool_)):
            raise ValueError(f"base_motion must be True or False, got {base_motion!r}")
        if base_motion and control_mode not in ("grasp_pose", "base_ee_delta"):
            raise ValueError(f"base_motion=True needs control_mode 'grasp_pose' (the env drives "
                             f"where a grasp needs it) or 'base_ee_delta', got {control_mode!r}")
        self.arm, self.base_motion = arm, bool(base_motion)
        self.n_objects = len(self.scene_options["objects"]) + (
            len(self.scene_options["distractors"]) if distractors is not None else n_distractors)

        robot = bare_pr2()
        self.robot_nq, self.robot_nv = robot.nq, robot.nv
        self.robot_joint_names = tuple(robot.joint(j).name for j in range(robot.njnt))
        mode = CONTROL_MODES[control_mode]
        self.controller: ControlMode = (mode(arm, self.base_motion) if control_mode == "grasp_pose"
                                        else mode(arm))
        self.control_mode = control_mode
        self.max_opening = self.controller.max_opening
        self._K = camera_intrinsics(robot, HEAD_CAMERA, self.width, self.height)
        self.observation_space = self._make_observation_space()
        self.action_space = self.controller.action_space
        self._action_low = self.action_space.low.astype(np.float64)
        self._action_high = self.action_space.high.astype(np.float64)

        self._pool: ScenePool | None = None
        self._resets = 0
        self.scene: Scene | None = None
        self.data: mujoco.MjData | None = None
        self._sensor: KinectSensor | None = None
        self._renderer: mujoco.Renderer | None = None
        self._viewer = None
        self._warned_no_display = False
        self._record = False
        self._frames: list[np.ndarray] = []

    # ----------------------------------------------------------------- spaces
    def _make_observation_space(self) -> spaces.Dict:
        inf = np.inf
        box = lambda shape: spaces.Box(-inf, inf, shape, np.float64)  # noqa: E731
        common = {
            "joint_pos": box((self.robot_nq,)),
            "joint_vel": box((self.robot_nv,)),
            "gripper_opening": spaces.Box(0.0, self.max_opening, (1,), np.float64),
            "tool_pose": box((4, 4)),
            "camera_K": box((3, 3)),
            "camera_pose": box((4, 4)),
            "base_pose": box((4, 4)),
        }
        if self.obs_mode == "rgbd":
            images = {
                "rgb": spaces.Box(0, 255, (self.height, self.width, 3), np.uint8),
                "depth": spaces.Box(0.0, self.kinect_config.max_range, (self.height, self.width),
                                    np.float32),
            }
            return spaces.Dict({**images, **common})
        return spaces.Dict({**common, "object_poses": box((self.n_objects, 4, 4)),
                            "target_pose": box((4, 4))})

    # ----------------------------------------------------------------- scene
    def _load_drawn_scene(self) -> None:
        """A scene from a seed drawn from the env's generator; a seed whose objects cannot all
        be placed (about 1 in 300 with the defaults) is passed over for the next draw."""
        for _ in range(SCENE_DRAWS):
            try:
                return self._load_scene(int(self.np_random.integers(0, 2**31 - 1)))
            except PlacementError:
                continue
        raise PlacementError(f"none of {SCENE_DRAWS} drawn scene seeds could place the objects "
                             f"with {self.scene_options}: use fewer objects or a wider "
                             "distance_range")

    def _load_scene(self, scene_seed: int) -> None:
        """Writes the scene of `scene_seed` into the pool's model; with options one pool
        cannot stand, builds the scene on its own (`build_scene`)."""
        if self._pool:
            scene = self._pool.scene(scene_seed, texture=self._renders)
        else:
            scene = build_scene(scene_seed, **self.scene_options)
        model = scene.model
        if self.scene is None or model is not self.scene.model:
            self._free_renderers()
            self.data = None
            self._forcerange = model.actuator_forcerange.copy()
            pads = [model.geom(name).id for side in SIDES for name in pad_geom_names(side)]
            self._pad_geoms = np.array(pads)
            self._sites = {side: model.site(tool_frame(side)).id for side in SIDES}
            self._base = model.body(BASE_BODY).id
            self._camera = model.camera(HEAD_CAMERA).id
            robot = model.body_rootid[model.geom_bodyid] == self._base
            # the table is fused into the world body: its geoms are the world's but the floor
            table = (model.geom_bodyid == 0) & (model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE)
            self._robot_geom, self._table_geom = robot, table
            self._substeps = max(1, round(CONTROL_DT / model.opt.timestep))
        else:  # the same model, another scene: the renderers stay, told what changed
            if self._sensor is not None:
                self._sensor.set_scene(scene, self._pool.texture_id if self._pool else None)
            if self._pool and self._renderer is not None:
                self._renderer._gl_context.make_current()
                mujoco.mjr_uploadTexture(model, self._renderer._mjr_context,
                                         self._pool.texture_id)
        # the gripper's force limit is changed by squeezing: every episode starts from the default
        model.actuator_forcerange[:] = self._forcerange
        self.scene = scene
        self._pads = PadSqueeze(model, self._pad_geoms, scene.geom_object, len(scene.objects))
        self._bodies = np.array([model.body(o.name).id for o in scene.objects])
        self._break_force = np.array([o.definition.break_force for o in scene.objects])
        self._names = tuple(o.name for o in scene.objects)
        self._kinds = tuple(o.kind for o in scene.objects)
        self._classes = tuple(o.optical_class for o in scene.objects)

    @property
    def kinect(self) -> KinectSensor | None:
        """The head Kinect's sensor: made at the first rgbd observation, kept across resets
        (a reconfiguring one makes it anew), freed by `close()`."""
        return self._sensor

    @property
    def scene_pool(self) -> ScenePool | None:
        """The one compiled model every reset writes its scene into (None before the first
        reset, or where the objects need a model of their own each scene)."""
        return self._pool or None

    def _choose_target(self, rule: str) -> int:
        objects = self.scene.objects
        glass = [i for i, o in enumerate(objects) if o.optical_class == "glass"] or \
            list(range(len(objects)))
        if rule == "nearest":
            return min(glass, key=lambda i: objects[i].distance)
        if rule == "random":
            return int(glass[self.np_random.integers(len(glass))])
        for i, o in enumerate(objects):
            if rule in (o.name, o.kind):
                return i
        raise ValueError(f"target {rule!r} is not in the scene; it has {list(self._names)} "
                         f"(or use 'nearest' / 'random')")

    # ----------------------------------------------------------------- what control modes use
    @property
    def target_name(self) -> str:
        return self._names[self._target]

    @property
    def side(self) -> str:
        """The arm the env controls now ("auto": the one the last grasp used)."""
        return self.controller.side

    def world_from_base(self) -> np.ndarray:
        return pose_matrix(self.data.xpos[self._base], self.data.xmat[self._base])

    def robot_touches_table(self) -> bool:
        data = self.data
        if data.ncon == 0:
            return False
        g1, g2 = data.contact.geom1[:data.ncon], data.contact.geom2[:data.ncon]
        return bool(np.any((self._robot_geom[g1] & self._table_geom[g2])
                           | (self._robot_geom[g2] & self._table_geom[g1])))

    def physics_step(self) -> None:
        mujoco.mj_step(self.scene.model, self.data)
        if self.data.ncon == 0:  # most steps nothing touches at all (resting objects sleep)
            self._forces = self._no_forces
            return
        self._forces = self._pads.at(self.scene.model, self.data)
        if self._forces.any():
            self._broken |= self._forces.max(axis=1) > self._break_force

    def control_step_done(self) -> None:
        if self._record:
            self._frames.append(self.render())

    # ----------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"scene_seed", "target", "record_frames"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; known: scene_seed, "
                             f"target, record_frames")
        due = self.reconfigure_every is not None and self._resets % self.reconfigure_every == 0
        if self._pool is None or (due and self._pool is not False):
            try:  # one compiled model for the scenes of every reset to come
                self._pool = ScenePool(**self.scene_options)
            except PoolError:
                self._pool = False
        if options.get("scene_seed") is not None:
            self._load_scene(int(options["scene_seed"]))
        else:
            self._load_drawn_scene()
        self._resets += 1
        if self.data is None:  # a new model: else the data is reset to the new scene below
            self.data = mujoco.MjData(self.scene.model)
        self.scene.reset(self.data)
        self.scene.settle(self.data, SETTLE_LIMIT)
        if self._viewer is not None:  # the viewer shows one MjData: reopen on the new one
            self._viewer.close()
            self._viewer = None
        self._target = self._choose_target(options.get("target", self.target_rule))
        target = self.scene.objects[self._target]
        grasps = target.definition.grasps
        self._grasp_height = grasps[0].height if grasps else 0.5 * target.definition.profile.height
        self._record = bool(options.get("record_frames", False))
        if self._record and self.render_mode != "rgb_array":
            raise ValueError("record_frames needs render_mode='rgb_array', got "
                             f"{self.render_mode!r}")
        self._broken = np.zeros(self.n_objects, bool)
        self._no_forces = np.zeros((self.n_objects, 2 * len(SIDES)))
        self._no_forces.flags.writeable = False  # shared by every step without contacts
        self._forces = self._no_forces
        self.controller.extra_info = {}
        self.controller.begin(self)
        self._frames = []
        observation, info = self._observe()
        if self.render_mode == "human":
            self.render()
        return observation, info

    def step(self, action):
        if self.data is None:
            raise ResetNeeded("call reset() before step()")
        action = self._checked(action)
        self._frames = []
        self.controller.extra_info = {}
        self.controller.apply(action, self)
        observation, info = self._observe()
        reward = self._reward(info)
        if self.render_mode == "human":
            self.render()
        return observation, reward, bool(info["is_success"] or info["broken"]), False, info

    def _checked(self, action) -> np.ndarray:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise InvalidAction(f"{self.control_mode} action must have shape "
                                f"{self.action_space.shape}, got {action.shape}")
        if not np.isfinite(action).all():
            raise InvalidAction(f"{self.control_mode} action has NaN or infinite entries: "
                                f"{action.tolist()}")
        return np.clip(action, self._action_low, self._action_high)

    # ----------------------------------------------------------------- observation
    def _poses_in_base(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(tool, camera in the optical convention, objects (N, 4, 4)) in the base frame, in
        one batch (a dozen small numpy calls a step, not three dozen)."""
        data = self.data
        rotation = data.xmat[self._base].reshape(3, 3)  # world from base
        site, camera = np.array([self._sites[self.side]]), np.array([self._camera])
        positions = np.concatenate((data.site_xpos[site], data.cam_xpos[camera],
                                    data.xpos[self._bodies]))
        matrices = np.concatenate((data.site_xmat[site], data.cam_xmat[camera],
                                   data.xmat[self._bodies])).reshape(-1, 3, 3)
        poses = np.zeros((len(positions), 4, 4))
        np.matmul(rotation.T, matrices, out=poses[:, :3, :3])
        poses[:, :3, 3] = (positions - data.xpos[self._base]) @ rotation
        poses[:, 3, 3] = 1.0
        poses[1, :3, :3] *= _OPTICAL_SIGNS
        return poses[0], poses[1], poses[2:]

    def _observe(self) -> tuple[dict, dict]:
        data = self.data
        tool_pose, camera_pose, object_poses = self._poses_in_base()
        observation = {
            "joint_pos": data.qpos[:self.robot_nq].copy(),
            "joint_vel": data.qvel[:self.robot_nv].copy(),
            "gripper_opening": np.array([self.controller.gripper.opening(data)]),
            "tool_pose": tool_pose,
            "camera_K": self._K.copy(),
            "camera_pose": camera_pose,
            "base_pose": self.world_from_base(),
        }
        extra: dict[str, Any] = {}
        if self.obs_mode == "rgbd":
            if self._sensor is None:
                self._sensor = KinectSensor(self.scene, self.width, self.height,
                                            self.kinect_config)
            frame = self._sensor.capture(data, self.np_random)
            # no reading (NaN) or beyond the range -> 0, in one pass (depths are never < 0)
            depth = np.where(frame.depth <= self.kinect_config.max_range, frame.depth,
                             np.float32(0.0))
            observation = {"rgb": frame.rgb, "depth": depth, **observation}
            extra["object_ids"] = frame.ground_truth.object_ids
        else:
            observation["object_poses"] = object_poses
            observation["target_pose"] = object_poses[self._target].copy()

        own = 2 * SIDES.index(self.side)
        pad_forces = self._forces[self._target, own:own + 2].copy()
        lift = float(data.xpos[self._bodies[self._target], 2] - self.scene.table.height)
        broken = bool(self._broken.any())
        grasp = evaluate(lift, pad_forces, broken)
        info = {
            "is_success": grasp.success,
            "broken": broken,
            "broken_objects": tuple(n for n, b in zip(self._names, self._broken) if b),
            "target": self._names[self._target],
            "target_index": self._target,
            "object_names": self._names,
            "object_kinds": self._kinds,
            "optical_classes": self._classes,
            "object_poses": object_poses,
            "lift_height": lift,
            "pad_forces": pad_forces,
            "scene_seed": self.scene.seed,
            "base_pose": observation["base_pose"].copy(),
            **extra,
            **self.controller.extra_info,
        }
        if self._record:
            info["frames"] = self._frames
        return observation, info

    def _reward(self, info: dict) -> float:
        if self.reward_type == "sparse":
            return 1.0 if info["is_success"] else 0.0
        distance = self.grasp_point_distance()
        touch = float(np.all(info["pad_forces"] > HELD_FORCE))
        lift = min(max(info["lift_height"], 0.0) / LIFTED, 1.0)
        return (-distance + 0.5 * touch + 2.0 * touch * lift
                + 10.0 * info["is_success"] - 10.0 * info["broken"])

    def grasp_point_distance(self) -> float:
        """The dense reward's `d`: the controlled tool frame's distance (m) to the target's
        first taught grasp point."""
        body = self._bodies[self._target]
        grasp_point = self.data.xpos[body] + self.data.xmat[body].reshape(3, 3)[:, 2] \
            * self._grasp_height
        return float(np.linalg.norm(self.data.site_xpos[self._sites[self.side]] - grasp_point))

    # ----------------------------------------------------------------- rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode= to "
                            "gymnasium.make")
            return None
        if self.data is None:
            raise ResetNeeded("call reset() before render()")
        if self.render_mode == "human":
            return self._render_human()
        if self._renderer is None:
            check_can_render()
            self._renderer = mujoco.Renderer(self.scene.model, self.render_height,
                                             self.render_width)
            if self.render_mode == "depth_array":
                self._renderer.enable_depth_rendering()
        self._renderer.update_scene(self.data, self.render_camera)
        return self._renderer.render()

    def _render_human(self) -> None:
        if self._viewer is None:
            if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                if not self._warned_no_display:
                    gym.logger.warn("render_mode='human' needs a display (DISPLAY or "
                                    "WAYLAND_DISPLAY); nothing is shown. Use 'rgb_array' "
                                    "headless.")
                    self._warned_no_display = True
                return None
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(self.scene.model, self.data)
        self._viewer.sync()
        return None

    def _free_renderers(self) -> None:
        if self._sensor is not None:
            self._sensor.close()
            self._sensor = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def close(self) -> None:
        self._free_renderers()
        super().close()

    def __getstate__(self) -> dict:
        """Pickles without its renderers (GL contexts and the sensor's threads cannot leave
        their process); they are made again on first use, and the copy steps and renders as
        the original does (its MjData through `data_pickle`)."""
        state = self.__dict__.copy()
        state.update(_sensor=None, _renderer=None, _viewer=None)
        if self.data is not None:
            state["data"] = data_state(self.data)
        return state

    def __setstate__(self, state: dict) -> None:
        if state["data"] is not None:
            state = {**state, "data": data_from_state(state["scene"].model, state["data"])}
        self.__dict__.update(state)


def _check_choices(obs_mode: str, control_mode: str, reward_type: str, render_mode: str | None,
                   target: str, sizes: dict[str, int], render_modes: list[str]) -> None:
    """Raises ValueError naming the first argument that is not one of its choices."""
    for name, value, allowed in (("obs_mode", obs_mode, OBS_MODES),
                                 ("control_mode", control_mode, tuple(CONTROL_MODES)),
                                 ("reward_type", reward_type, REWARD_TYPES)):
        if value not in allowed:
            raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    if render_mode is not None and render_mode not in render_modes:
        raise ValueError(f"render_mode must be None or one of {render_modes}, got "
                         f"{render_mode!r}")
    for name, value in sizes.items():
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if not isinstance(target, str) or not target:
        raise ValueError(f"target must be 'nearest', 'random' or an object name, got {target!r}")


def _kinect_config(value: KinectConfig | Mapping[str, Any] | None) -> KinectConfig:
    """A KinectConfig from one, a dict of its fields, or None (the defaults)."""
    if isinstance(value, Mapping):
        return KinectConfig(**value)
    if value is None:
        return KinectConfig()
    if not isinstance(value, KinectConfig):
        raise TypeError(f"kinect_config must be a KinectConfig or a dict of its fields, "
                        f"got {type(value).__name__}")
    return value
