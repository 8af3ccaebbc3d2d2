"""The env is learnable: the scripted expert lifts, its episodes go into Minari and come
back as they were, behaviour cloning and SAC train on them and on the env."""

from __future__ import annotations

import json

import numpy as np
import pytest

from policies import ScriptedExpert
from policies.cloned import ClonedPolicy, state_features
from transgrasp.experiments.policy_eval import PolicyEvalConfig
from policies.scripted_expert import Phase
from transgrasp.learning.bc import BCConfig, train_bc
from transgrasp.learning.demos import (DemoConfig, DemoError, ExecutedNoise, demo_dataset_id,
                                       episode_seeds, load_demos, record_demos)
from transgrasp.learning.rl import RLConfig, train_rl
from transgrasp.learning.task import TASK_STEPS, make_task_env

EXPERT_SEEDS = (5100, 5101, 5102)  # task seeds looked at while building the expert


def _run_expert(seed: int, control_mode: str = "ee_delta") -> tuple[dict, ScriptedExpert, int]:
    env = make_task_env(control_mode=control_mode)
    expert = ScriptedExpert(control_mode)
    observation, info = env.reset(seed=seed)
    steps = 0
    while True:
        observation, _, terminated, truncated, info = env.step(expert(observation, info))
        steps += 1
        if terminated or truncated:
            break
    env.close()
    return info, expert, steps


@pytest.mark.slow
@pytest.mark.parametrize("seed", EXPERT_SEEDS)
def test_the_scripted_expert_lifts_the_target_in_ee_delta_steps(seed: int) -> None:
    info, expert, steps = _run_expert(seed)
    assert info["is_success"] and not info["broken"], (expert.phase, info["lift_height"])
    assert expert.phase in (Phase.LIFT, Phase.HOLD) and steps < TASK_STEPS
    assert 0.5 < float(info["pad_forces"].min()) and float(info["pad_forces"].max()) < 20.0


def test_the_scripted_expert_refuses_modes_it_cannot_act_in() -> None:
    with pytest.raises(ValueError, match="grasp_pose"):
        ScriptedExpert("grasp_pose")
    with pytest.raises(ValueError, match="one arm"):
        ScriptedExpert("ee_delta", arm="auto")


@pytest.fixture(scope="module")
def demo_store(tmp_path_factory):
    """Two expert episodes recorded in two runs (the second resumes the first)."""
    out = tmp_path_factory.mktemp("demos")
    record_demos(DemoConfig(episodes=1, seed_start=EXPERT_SEEDS[0]), out)
    config = DemoConfig(episodes=2, seed_start=EXPERT_SEEDS[0])
    summary = record_demos(config, out)
    return out, config, summary


def test_demos_are_a_minari_set_whose_episodes_replay_to_the_same_observations(demo_store
                                                                               ) -> None:
    out, config, summary = demo_store
    assert summary["episodes"] == 2 and summary["lifted"] == 2
    # the second run stepped one episode; planning and resets make recording slower than stepping
    assert 0 < summary["env_steps_per_s_with_planning"] < summary["env_steps_per_s_this_run"]
    assert episode_seeds(out, config) == [EXPERT_SEEDS[0], EXPERT_SEEDS[0] + 1]
    dataset = load_demos(out, demo_dataset_id(config))
    assert dataset.spec.env_spec.kwargs["control_mode"] == "ee_delta"
    assert dataset.spec.env_spec.max_episode_steps == TASK_STEPS
    assert "ScriptedExpert" in dataset.storage.metadata["algorithm_name"]
    env = dataset.recover_environment()
    for seed, episode in zip(episode_seeds(out, config), dataset.iterate_episodes()):
        assert len(episode.observations["tool_pose"]) == len(episode.actions) + 1
        assert episode.terminations[-1] and episode.rewards[-1] == 1.0
        observation, _ = env.reset(seed=seed)
        for k, action in enumerate(episode.actions):
            for key, value in observation.items():
                np.testing.assert_array_equal(episode.observations[key][k], value, err_msg=key)
            observation, *_ = env.step(action)
        np.testing.assert_array_equal(episode.observations["joint_pos"][-1],
                                      observation["joint_pos"])
    env.close()


def test_demos_refuse_to_resume_a_set_of_other_settings(demo_store) -> None:
    out, config, _ = demo_store
    with pytest.raises(DemoError, match="recorded with"):
        record_demos(DemoConfig(episodes=2, seed_start=EXPERT_SEEDS[0] + 7), out)
    with pytest.raises(DemoError, match="no demonstrations"):
        load_demos(out, "transgrasp/pr2-glass-grasp/nothing-v0")


def test_injected_noise_is_seeded_spares_the_gripper_and_the_expert_corrects_from_it() -> None:
    env = ExecutedNoise(make_task_env(), 0.3)
    action = np.array([1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.25], np.float32)
    executed = []
    for _ in range(2):
        env.reset(seed=EXPERT_SEEDS[0])
        env.step(action)
        executed.append(env.executed.copy())
    np.testing.assert_array_equal(executed[0], executed[1])
    assert executed[0][-1] == action[-1] and not np.allclose(executed[0][:-1], action[:-1])
    assert np.all(np.abs(executed[0]) <= 1.0)
    # the expert's next action makes up for what the noise did to the env's target
    observation, info = env.reset(seed=EXPERT_SEEDS[0])
    expert, twin = ScriptedExpert(), ScriptedExpert()
    clean = expert(observation, info)
    np.testing.assert_array_equal(twin(observation, info), clean)
    pushed = clean.copy()
    pushed[0] = -1.0  # the target sent the other way along x
    expert.executed(pushed)
    observation, *_ = env.unwrapped.step(pushed)  # noise-free: the test picks the error
    twin.executed(clean)
    assert expert(observation, info)[0] > twin(observation, info)[0]
    env.close()


def test_noise_settings_are_checked() -> None:
    with pytest.raises(DemoError, match="noise must be in"):
        DemoConfig(noise=-0.1)
    with pytest.raises(DemoError, match="joint angles"):
        DemoConfig(noise=0.2, control_mode="joint_pos")


def test_behaviour_cloning_fits_the_demos_and_acts_on_observations(demo_store, tmp_path
                                                                   ) -> None:
    out, _, _ = demo_store
    model = tmp_path / "bc.pt"
    card = train_bc(BCConfig(steps=300, batch=64, checkpoint_every=100, validation_share=0.0),
                    [out], model)
    losses = [point["loss"] for point in card["history"]]
    assert losses[-1] < 0.5 * losses[0] and card["transitions"] > 300
    policy = ClonedPolicy.load(model)
    env = make_task_env()
    observation, _ = env.reset(seed=1)
    action = policy(observation)
    assert action.shape == (7,) and np.all(np.abs(action) <= 1.0)
    assert state_features(observation).shape == (41 + 3 * len(observation["object_poses"]),)
    env.close()
    other = tmp_path / "bc_seed1.pt"
    train_bc(BCConfig(steps=300, batch=64, checkpoint_every=100, validation_share=0.0, seed=1),
             [out], other)
    second = ClonedPolicy.load(other)(observation)
    assert not np.allclose(action, second)  # another seed, another clone
    assert np.allclose(ClonedPolicy.load(model, other)(observation), (action + second) / 2,
                       atol=1e-6)  # an ensemble acts as the mean of its clones
    with pytest.raises(ValueError, match="not found"):
        PolicyEvalConfig(models=(str(model), str(tmp_path / "missing.pt")))
    resumed = train_bc(BCConfig(steps=400, batch=64, checkpoint_every=100,
                                validation_share=0.0), [out], model)
    assert [p["step"] for p in resumed["history"]] == [100, 200, 300, 400]


def test_sac_trains_on_the_dense_reward_logs_its_terms_and_resumes(tmp_path) -> None:
    config = RLConfig(algorithm="sac", steps=200, eval_every=100, eval_episodes=1,
                      max_episode_steps=40)
    curve = train_rl(config, tmp_path / "sac")
    assert [p["steps"] for p in curve] == [100, 200]
    assert curve[0]["train_episodes"] >= 2
    terms = curve[0]["reward_terms"]
    assert 0.2 < terms["distance"] < 1.5 and terms["success"] == 0.0
    assert all(0.0 <= p[k] <= 1.0 for p in curve for k in ("tipped", "knocked"))
    lines = (tmp_path / "sac" / "curve.jsonl").read_text().splitlines()
    assert [json.loads(line)["steps"] for line in lines] == [100, 200]
    more = train_rl(RLConfig(**{**config.__dict__, "steps": 300}), tmp_path / "sac")
    assert [p["steps"] for p in more] == [100, 200, 300]
    assert more[2]["seconds"] > more[1]["seconds"]  # the clock runs on across a resume
