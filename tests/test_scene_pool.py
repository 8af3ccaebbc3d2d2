"""The scene pool: one compiled model per env, every reset's scene build_scene's own."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import transgrasp_env  # noqa: F401  (registers the env)
from transgrasp_env.scene import build_scene
from transgrasp_env.scene.pool import PoolError, ScenePool


@pytest.fixture(scope="module")
def pool() -> ScenePool:
    return ScenePool()


@pytest.mark.parametrize("seed", [0, 41, 2024])
def test_a_pool_scene_is_build_scenes_scene(pool, seed) -> None:
    scene = pool.scene(seed)
    reference = build_scene(seed)
    assert [o.name for o in scene.objects] == [o.name for o in reference.objects]
    for ours, theirs in zip(scene.objects, reference.objects):
        np.testing.assert_allclose(ours.pose, theirs.pose, rtol=0, atol=1e-9)
    data, expected = mujoco.MjData(scene.model), mujoco.MjData(reference.model)
    scene.reset(data)
    reference.reset(expected)
    np.testing.assert_array_equal(data.qpos[:29], expected.qpos[:29])  # robot, head aimed
    for placed in scene.objects:
        np.testing.assert_array_equal(data.body(placed.name).xpos, expected.body(placed.name).xpos)
    # the look: the table top's texels and the lamps
    m, r = scene.model, reference.model
    texels = slice(m.tex_adr[m.texture("table_top").id], None)
    size = r.tex_data.size - r.tex_adr[r.texture("table_top").id]
    np.testing.assert_array_equal(m.tex_data[texels][:size],
                                  r.tex_data[r.tex_adr[r.texture("table_top").id]:])
    lamps = [r.light(i).name for i in range(r.nlight) if r.light(i).name.startswith("lamp_")]
    for name in lamps:
        np.testing.assert_array_equal(m.light(name).pos, r.light(name).pos)
        np.testing.assert_array_equal(m.light(name).diffuse, r.light(name).diffuse)
    assert sum(int(m.light(f"lamp_{i}").active[0]) for i in range(3)) == len(lamps)


def test_bodies_out_of_the_scene_are_parked_without_collisions(pool) -> None:
    scene = pool.scene(5)
    model = scene.model
    inside = {o.name for o in scene.objects}
    parked = [n for n in pool.definitions if n not in inside]
    assert parked  # 6 distractor kinds, 3 drawn
    data = mujoco.MjData(model)
    scene.reset(data)
    for _ in range(50):
        mujoco.mj_step(model, data)
    for name in parked:
        body = model.body(name).id
        assert data.xpos[body][2] < -2.0  # under the floor, and it stays there
        geoms = np.flatnonzero(model.geom_bodyid == body)
        assert not model.geom_contype[geoms].any() and not model.geom_conaffinity[geoms].any()
    for name in inside:
        assert abs(data.body(name).xpos[2] - scene.table.height) < 0.01  # on the table


def test_env_resets_keep_one_model_and_its_renderers_and_stay_deterministic() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="rgbd", width=80, height=60)
    env.reset(seed=0)
    model, sensor = env.unwrapped.scene.model, env.unwrapped.kinect
    seeds = []
    for seed in (1, 2, 3):
        _, info = env.reset(seed=seed)
        seeds.append(info["scene_seed"])
        assert env.unwrapped.scene.model is model and env.unwrapped.kinect is sensor
    assert len(set(seeds)) == 3
    # after other episodes, a seed gives what a fresh env gives, bit for bit
    fresh = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="rgbd", width=80, height=60)
    a, _ = env.reset(seed=11)
    b, _ = fresh.reset(seed=11)
    env.action_space.seed(0)
    for _ in range(5):
        action = env.action_space.sample()
        a, *_ = env.step(action)
        b, *_ = fresh.step(action)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    env.close()
    fresh.close()


def test_reconfigure_every_compiles_a_fresh_pool_on_schedule() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", reconfigure_every=2)
    models = []
    for seed in range(5):
        env.reset(seed=seed)
        models.append(env.unwrapped.scene.model)
    assert models[0] is models[1] and models[2] is models[3]
    assert models[1] is not models[2] and models[3] is not models[4]
    with pytest.raises(ValueError, match="reconfigure_every"):
        gym.make("TransGrasp/PR2GlassGrasp-v0", reconfigure_every=0)
    env.close()


def test_options_a_pool_cannot_stand_fall_back_to_building_each_scene() -> None:
    with pytest.raises(PoolError):
        ScenePool(objects=("beaker_250ml", "black_mug"))
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state",
                   objects=("beaker_250ml", "black_mug"), n_distractors=2)
    _, info = env.reset(seed=0)
    reference = build_scene(info["scene_seed"], **env.unwrapped.scene_options)
    assert [o.name for o in env.unwrapped.scene.objects] == [o.name for o in reference.objects]
    env.close()


def test_only_an_env_that_renders_writes_the_table_top_texels() -> None:
    versions = {}
    for obs_mode in ("state", "rgbd"):
        env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode=obs_mode, width=64, height=48)
        env.reset(seed=0)
        pool = env.unwrapped.scene_pool
        first = pool.texture_version
        env.reset(seed=1)
        versions[obs_mode] = pool.texture_version - first
        env.close()
    assert versions == {"state": 0, "rgbd": 1}
