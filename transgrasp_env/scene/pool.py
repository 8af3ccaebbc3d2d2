"""A scene pool: one compiled model that stands any scene of one set of options, by seed.

`build_scene` compiles a model per seed (≈ 0.14 s, and new GL contexts for its renderers).
A `ScenePool` compiles once a model holding a body for every object any of its scenes can
draw; `scene(seed)` then draws the same layout `build_scene(seed, **options)` draws — the
objects, where each stands, the head's aim, the table's look, the lamps — and writes it
into the model: the `home` keyframe's poses, the table top's texels and gloss, the lamps.
Bodies a scene does not hold are parked under the floor, without collisions, floating
(gravity compensated) and so asleep. The scene's objects and poses are `build_scene`'s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from transgrasp_env.errors import SceneError
from transgrasp_env.objects import (THESIS_OBJECTS, ObjectDefinition, check_unique_names,
                                    list_objects, load_object)
from transgrasp_env.pr2.model import bare_pr2, load_pr2_spec
from transgrasp_env.pr2.names import HOME_KEYFRAME
from transgrasp_env.scene.builder import (DISTRACTOR_CLASSES, Layout, ObjectSource, Scene,
                                          _definition, _geom_tables, draw_layout,
                                          instance_names, set_home)
from transgrasp_env.scene.contact import WORLD_CONAFFINITY, WORLD_CONTYPE
from transgrasp_env.scene.lighting import MAX_LAMPS, add_lamp, draw_lamps, write_lamps
from transgrasp_env.scene.object_bodies import add_object_assets, add_object_body
from transgrasp_env.scene.table import Table, TableLook, add_table, top_texture_pixels

PARKED_DEPTH = 3.0  # m below the floor where bodies out of the scene wait


class PoolError(SceneError):
    """Options whose scenes one pool cannot stand (a drawn distractor of an object's kind)."""


class ScenePool:
    """One compiled model for every scene `build_scene(seed, **options)` can make."""

    def __init__(self, objects: Sequence[ObjectSource] = THESIS_OBJECTS, n_distractors: int = 3,
                 distractors: Sequence[ObjectSource] | None = None,
                 distance_range: tuple[float, float] = (0.45, 1.0), table: Table = Table(),
                 object_ranges: Mapping[str, tuple[float, float]] | None = None) -> None:
        self.options = dict(objects=tuple(objects), n_distractors=n_distractors,
                            distractors=None if distractors is None else tuple(distractors),
                            distance_range=distance_range, table=table,
                            object_ranges=object_ranges)
        self.table = table
        fixed = [_definition(o) for o in objects]
        if distractors is not None:
            fixed += [_definition(o) for o in distractors]
            drawn: list[ObjectDefinition] = []
        else:
            drawn = [load_object(name) for cls in DISTRACTOR_CLASSES for name in list_objects(cls)]
            clash = {d.name for d in drawn} & {d.name for d in fixed}
            if clash:
                raise PoolError(f"objects {sorted(clash)} may also be drawn as distractors: "
                                "their scene names then depend on the draw")
        check_unique_names(fixed + drawn)
        names = list(instance_names(fixed)) + [d.name for d in drawn]
        self._definitions = {name: d for name, d in zip(names, fixed + drawn)}

        spec = load_pr2_spec()
        spec.modelname = "transgrasp scene pool"
        rng = np.random.default_rng(0)  # placeholders: every scene writes its own
        add_table(spec, table, TableLook.draw(rng))
        for index in range(MAX_LAMPS):
            add_lamp(spec, index, draw_lamps(table.centre, rng)[0])
        for defn in {d.name: d for d in fixed + drawn}.values():
            add_object_assets(spec, defn)
        for index, (name, defn) in enumerate(self._definitions.items()):
            add_object_body(spec, defn, name, self._parked(index), 0.0)
        set_home(spec, bare_pr2().key(HOME_KEYFRAME).qpos.copy(), self._parked_qpos())
        self.model = spec.compile()
        model = self.model
        self._body = {name: model.body(name).id for name in self._definitions}
        self._qpos = {name: model.jnt_qposadr[model.body_jntadr[b]] for name, b in self._body.items()}
        self._geoms = {name: np.flatnonzero(model.geom_bodyid == b) for name, b in self._body.items()}
        self._collides = {name: model.geom_contype[g] != 0 for name, g in self._geoms.items()}
        self._home = model.key(HOME_KEYFRAME).id
        self._texture = model.texture("table_top").id
        self._top = model.material("table_top").id
        self._robot_nq = bare_pr2().nq
        self._parked_key = self._parked_qpos()
        heads = ("head_pan_joint", "head_tilt_joint")
        self._head_ctrl = [model.actuator(joint.removesuffix("_joint")).id for joint in heads]
        self._head_qpos = [int(bare_pr2().joint(joint).qposadr[0]) for joint in heads]
        self.texture_version = 0  # counts the writes of the top's texels

    def _parked(self, index: int) -> np.ndarray:
        return np.array([0.4 * index, 0.0, -PARKED_DEPTH])

    def _parked_qpos(self) -> np.ndarray:
        return np.concatenate([[*self._parked(i), 1.0, 0.0, 0.0, 0.0]
                               for i in range(len(self._definitions))])

    @property
    def definitions(self) -> dict[str, ObjectDefinition]:
        """Every body the pool holds (scene name → definition), in the scene or parked."""
        return dict(self._definitions)

    def scene(self, seed: int, texture: bool = True) -> Scene:
        """Writes the scene of `seed` into the pool's model (start it with `reset(data)`);
        `texture=False` leaves the table top's texels as they were (for a model that is
        never rendered: making them is a third of a scene's writing)."""
        layout = draw_layout(seed, **self.options)
        self._write(layout, texture)
        placed = layout.placed()
        classes, owners = _geom_tables(self.model, placed)
        return Scene(model=self.model, seed=int(seed), objects=tuple(placed), table=self.table,
                     geom_optical_class=classes, geom_object=owners)

    def _write(self, layout: Layout, texture: bool) -> None:
        model = self.model
        key_qpos = model.key_qpos[self._home]
        key_qpos[:self._robot_nq] = layout.robot_qpos
        key_qpos[self._robot_nq:] = self._parked_key
        inside = set(layout.names)
        object_qpos = layout.object_qpos().reshape(-1, 7)
        for name, qpos in zip(layout.names, object_qpos):
            address = self._qpos[name]
            key_qpos[address:address + 7] = qpos
        for name, body in self._body.items():
            here = name in inside
            geoms = self._geoms[name][self._collides[name]]
            model.geom_contype[geoms] = WORLD_CONTYPE if here else 0
            model.geom_conaffinity[geoms] = WORLD_CONAFFINITY if here else 0
            model.body_gravcomp[body] = 0.0 if here else 1.0
        model.key_ctrl[self._home, self._head_ctrl] = layout.robot_qpos[self._head_qpos]
        if texture:
            start = model.tex_adr[self._texture]
            texels = top_texture_pixels(layout.look)
            model.tex_data[start:start + texels.size] = texels
            self.texture_version += 1
        model.mat_specular[self._top] = layout.look.specular
        model.mat_shininess[self._top] = layout.look.shininess
        write_lamps(model, list(layout.lamps))

    @property
    def texture_id(self) -> int:
        """The table top's texture: a renderer re-uploads it after each `scene`."""
        return self._texture
