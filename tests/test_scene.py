"""Seeded scenes: reproducible, non-overlapping, in view, settling upright, with clear errors."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from transgrasp_env import build_scene
from transgrasp_env.errors import SceneError
from transgrasp_env.objects import THESIS_OBJECTS, ObjectDefinitionError, load_object
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.scene.contact import ROBOT_CONTYPE


@pytest.fixture(scope="module")
def scene():
    return build_scene(11)


def _model_fingerprint(model: mujoco.MjModel) -> list[np.ndarray]:
    return [model.key_qpos.copy(), model.geom_rgba.copy(), model.mat_rgba.copy(),
            model.light_pos.copy(), model.light_diffuse.copy(), model.tex_data.copy(),
            model.body_mass.copy()]


def test_same_seed_same_scene_other_seed_other_scene(scene) -> None:
    again = build_scene(11)
    assert [o.name for o in again.objects] == [o.name for o in scene.objects]
    for a, b in zip(_model_fingerprint(scene.model), _model_fingerprint(again.model)):
        np.testing.assert_array_equal(a, b)
    other = build_scene(12)
    assert any(a.shape != b.shape or not np.array_equal(a, b)
               for a, b in zip(_model_fingerprint(scene.model), _model_fingerprint(other.model)))


def test_holds_the_thesis_objects_and_distractors(scene) -> None:
    kinds = [o.kind for o in scene.objects]
    assert kinds[:5] == list(THESIS_OBJECTS)
    assert len(kinds) == 8
    assert all(o.optical_class != "glass" for o in scene.objects[5:])
    for index, placed in enumerate(scene.objects):
        owned = np.flatnonzero(scene.geom_object == index)
        assert len(owned) >= 2  # the render mesh and at least one collision piece
        assert {scene.geom_optical_class[g] for g in owned} == {placed.optical_class}
    assert scene.geom_optical_class[scene.model.geom("table_top").id] == "diffuse"


def test_objects_stand_apart_on_the_table_within_the_distance_range() -> None:
    for near, far in ((0.4, 0.6), (0.5, 0.9), (0.9, 1.3)):
        scene = build_scene(3, n_distractors=1, distance_range=(near, far))
        for i, a in enumerate(scene.objects):
            assert near <= a.distance <= far
            assert scene.table.contains(a.position[:2], a.definition.profile.max_radius)
            for b in scene.objects[i + 1:]:
                gap = np.linalg.norm(a.position[:2] - b.position[:2])
                assert gap > a.definition.profile.max_radius + b.definition.profile.max_radius


def test_every_object_is_seen_by_the_head_camera(scene) -> None:
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with mujoco.Renderer(scene.model, 240, 320) as renderer:
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, HEAD_CAMERA)
        segmentation = renderer.render()
    geom_ids = segmentation[..., 0]
    for index, placed in enumerate(scene.objects):
        visual = scene.model.geom(f"{placed.name}_visual").id
        assert np.count_nonzero(geom_ids == visual) > 20, placed.name
    # and no robot arm in front of them
    arm_bodies = {b for b in range(scene.model.nbody) if "_arm" in scene.model.body(b).name
                  or "gripper" in scene.model.body(b).name}
    seen = np.unique(geom_ids[geom_ids >= 0])
    assert not {int(scene.model.geom_bodyid[g]) for g in seen} & arm_bodies


def test_objects_dropped_on_the_table_settle_upright_within_a_second(scene) -> None:
    model = scene.model
    data = mujoco.MjData(model)
    scene.reset(data)
    for placed in scene.objects:  # lift each object 2 cm and let it fall
        data.qpos[model.joint(f"{placed.name}_joint").qposadr[0] + 2] += 0.02
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    for placed in scene.objects:
        body = data.body(placed.name)
        assert body.xmat.reshape(3, 3)[2, 2] > np.cos(np.radians(2.0)), placed.name
        assert np.linalg.norm(body.xpos[:2] - placed.position[:2]) < 0.005, placed.name
        assert abs(body.xpos[2] - scene.table.height) < 0.002, placed.name
        dof = model.jnt_dofadr[model.joint(f"{placed.name}_joint").id]
        assert np.linalg.norm(data.qvel[dof:dof + 3]) < 0.01, placed.name


def test_robot_geoms_never_collide_with_each_other(scene) -> None:
    model = scene.model
    robot = [g for g in range(model.ngeom) if model.geom_contype[g] == ROBOT_CONTYPE]
    assert len(robot) > 10
    for g in robot:
        assert model.geom_conaffinity[g] & ROBOT_CONTYPE == 0
    assert model.geom_conaffinity[model.geom("table_top").id] & ROBOT_CONTYPE


def test_a_users_own_object_file_joins_a_scene(tmp_path) -> None:
    source = load_object("beaker_250ml").source
    text = open(source).read().replace('name = "beaker_250ml"', 'name = "my_beaker"')
    path = tmp_path / "my_beaker.toml"
    path.write_text(text)
    scene = build_scene(0, objects=[path], n_distractors=0)
    assert [o.kind for o in scene.objects] == ["my_beaker"]


def test_bad_requests_get_errors_that_say_what_was_wrong() -> None:
    with pytest.raises(SceneError, match="distance_range"):
        build_scene(0, distance_range=(0.9, 0.5))
    with pytest.raises(SceneError, match="seed"):
        build_scene(-1)
    with pytest.raises(SceneError, match="could not place"):
        build_scene(0, objects=THESIS_OBJECTS * 3, distance_range=(0.4, 0.5), attempts=3)
    with pytest.raises(SceneError, match="n_distractors"):
        build_scene(0, n_distractors=50)
    with pytest.raises(ObjectDefinitionError, match="no_such_glass"):
        build_scene(0, objects=["no_such_glass"])


def test_the_table_tops_grain_marks_the_share_of_texels_its_look_draws() -> None:
    from transgrasp_env.scene.table import TEXTURE_SIZE, TableLook, top_texture_pixels

    colour = np.array([0.5, 0.6, 0.7])
    counts = []
    for grain in (0.02, 0.1, 0.2):
        look = TableLook(colour=colour, grain=grain, mark_shade=0.8, specular=0.1, shininess=0.2)
        texels = top_texture_pixels(look).reshape(-1, 3)
        base, mark = (255 * colour).astype(np.uint8), (255 * colour * 0.8).astype(np.uint8)
        marked = np.all(texels == mark, axis=1)
        assert np.all(marked | np.all(texels == base, axis=1))  # two colours only
        n = TEXTURE_SIZE ** 2
        assert abs(marked.sum() - grain * n) < 4 * np.sqrt(grain * (1 - grain) * n)
        counts.append(marked)
    assert np.all(counts[1] <= counts[2]) and np.all(counts[0] <= counts[1])  # one pattern


def _reference_spots(radii, ranges, table, rng, tries=200):
    """sample_spots as numpy writes it: `rng.uniform` draws, vector norms."""
    from transgrasp_env.scene.placement import CLEARANCE, EDGE_MARGIN, MAX_BEARING

    spots = []
    for radius, (near, far) in zip(radii, ranges):
        for _ in range(tries):
            distance = np.sqrt(rng.uniform(near ** 2, far ** 2))
            bearing = rng.uniform(-MAX_BEARING, MAX_BEARING)
            xy = distance * np.array([np.cos(bearing), np.sin(bearing)])
            if not table.contains(xy, radius + EDGE_MARGIN):
                continue
            if all(np.linalg.norm(xy - s[0]) >= radius + s[1] + CLEARANCE for s in spots):
                spots.append((xy, radius, float(rng.uniform(-np.pi, np.pi))))
                break
        else:
            return None
    return spots


def test_spot_sampling_draws_what_numpys_uniform_draws() -> None:
    from transgrasp_env.scene import Table
    from transgrasp_env.scene.placement import sample_spots

    radii = [0.04, 0.035, 0.03, 0.05, 0.045, 0.02, 0.04, 0.06]
    ranges = [(0.45, 1.0)] * 8
    for seed in range(60):
        ours = sample_spots(radii, ranges, Table(), np.random.default_rng(seed))
        theirs = _reference_spots(radii, ranges, Table(), np.random.default_rng(seed))
        assert (ours is None) == (theirs is None)
        for spot, (xy, radius, yaw) in zip(ours or [], theirs or []):
            np.testing.assert_array_equal(spot.xy, xy)
            assert spot.yaw == yaw and spot.radius == radius
