"""The Gymnasium environments: the API checker, spaces, and episodes equal to Rust's."""

from __future__ import annotations

import warnings

import gymnasium as gym
import kestrel_rl
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from kestrel_rl.envs import HelicopterHoverVecEnv, QuadrupedWalkVecEnv

HOVER = "kestrel/HelicopterHover-v0"
QUADRUPED = "kestrel/QuadrupedWalk-v0"
#: The one warning the quadruped may raise: its actions are joint angles, not [-1, 1].
NOT_NORMALISED = "recommend using a symmetric and normalized space"


def checker_warnings(env_id: str, **kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id, **kwargs).unwrapped)
    return [str(w.message) for w in caught]


def test_check_env_passes_on_hover_without_warnings():
    assert checker_warnings(HOVER) == []


def test_check_env_passes_on_the_quadruped_warning_only_that_actions_are_angles():
    caught = checker_warnings(QUADRUPED, episode_s=1.0)
    assert all(NOT_NORMALISED in w for w in caught), caught


@pytest.mark.parametrize(
    ("env_id", "dtype", "shapes"),
    [(HOVER, np.float64, (12, 4)), (QUADRUPED, np.float32, (34, 12))],
)
def test_spaces_and_dtypes_are_what_the_env_returns(env_id, dtype, shapes):
    env = gym.make(env_id)
    assert env.observation_space.dtype == dtype and env.action_space.dtype == dtype
    assert (env.observation_space.shape, env.action_space.shape) == ((shapes[0],), (shapes[1],))
    obs, info = env.reset(seed=3)
    assert obs.dtype == dtype and obs in env.observation_space and info["seed"] == 3
    obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
    assert obs.dtype == dtype and obs in env.observation_space
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool


def play(env: gym.Env, seed: int, actions: np.ndarray):
    """Steps `env` from `seed` through `actions` in turn until the episode ends."""
    observations = [env.reset(seed=seed)[0]]
    rewards, terminated, truncated = [], [], []
    for t in range(10**6):
        obs, r, term, trunc, info = env.step(actions[t % len(actions)])
        observations.append(obs)
        rewards.append(r)
        terminated.append(term)
        truncated.append(trunc)
        if term or trunc:
            return np.array(observations), np.array(rewards), terminated, truncated, info
    raise AssertionError("the episode never ended")


def assert_same_episode(env: gym.Env, seed: int, actions: np.ndarray):
    obs, rewards, terminated, truncated, _ = play(env, seed, actions)
    ref_obs, ref_rewards, ref_terminated, ref_truncated = env.unwrapped._sim._reference_episode(
        seed, actions
    )
    np.testing.assert_array_equal(obs, ref_obs)
    np.testing.assert_array_equal(rewards, ref_rewards)
    assert terminated == list(ref_terminated) and truncated == list(ref_truncated)
    return obs, rewards, terminated


def test_seeded_hover_episodes_are_the_rust_episodes_step_for_step():
    env = gym.make(HOVER, gusts=1.0, wind="sinusoidal", episode_steps=200)
    trims = np.array([0.02, 0.0, 0.0, 0.23])
    # Open loop near the trims it drifts off and crashes: both ends of an episode are seen.
    actions = trims + 0.02 * np.random.default_rng(1).standard_normal((200, 4))
    ends = set()
    for seed in (0, 5):
        _, _, terminated = assert_same_episode(env, seed, actions)
        ends.add(terminated[-1])
    calm = gym.make(HOVER, gusts=0.0, episode_steps=30)
    _, _, terminated = assert_same_episode(calm, 0, np.tile(trims, (30, 1)))
    assert ends == {True} and terminated[-1] is False


def test_seeded_quadruped_episodes_are_the_rust_episodes_step_for_step():
    env = gym.make(QUADRUPED, episode_s=0.5, terrain="rough", friction=(0.6, 0.9))
    low, high = env.action_space.low, env.action_space.high
    rng = np.random.default_rng(2)
    # A random walk of the targets about the middle of the joint ranges: smooth, as a policy's
    # targets are (the servos track the targets' rate, so independent jumps every 10 ms would
    # be velocity commands of several rad/s).
    wander = np.cumsum(0.01 * (high - low) * rng.uniform(-1, 1, (50, 12)), axis=0)
    actions = (0.5 * (low + high) + wander).astype(np.float32)
    _, rewards, terminated = assert_same_episode(env, 11, actions)
    assert len(rewards) == 50 and terminated[-1] is False


def test_the_hover_task_flies_the_env_episode_the_python_controller_flies(hover_toml):
    """The task's rollout and a Python loop over the Gymnasium env score the same return."""
    task = kestrel_rl.HoverTask.from_config(hover_toml)
    env = gym.make(HOVER, config=hover_toml)
    controller = kestrel_rl.HoverController(task.initial)
    for seed in (4, 9):
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(controller.act(obs))
            total += reward
            done = terminated or truncated
        expected = task.evaluate(task.initial[None, :], np.array([seed], np.uint64))[0]
        assert total == expected and info["status"] == "flying"


def test_keywords_reach_the_simulation():
    def first_rewards(env_id, seed=0, **kwargs):
        """Rewards of the first steps (a standing quadruped touches the bumps after ~0.2 s)."""
        env = gym.make(env_id, **kwargs)
        env.reset(seed=seed)
        space = env.action_space
        if env_id == HOVER:
            action, steps = [0.02, 0.0, 0.0, 0.23], 5
        else:
            action, steps = (space.low + space.high) / 2, 40
        return [env.step(action)[1] for _ in range(steps)]

    assert first_rewards(HOVER, gusts=0.0, seed=1) == first_rewards(HOVER, gusts=0.0, seed=2)
    assert first_rewards(HOVER, seed=1) != first_rewards(HOVER, seed=2)
    assert first_rewards(HOVER, wind={"kind": "constant", "max_speed_m_s": 3.0}) != first_rewards(
        HOVER
    )
    assert first_rewards(QUADRUPED, terrain="rough") != first_rewards(QUADRUPED)
    assert first_rewards(QUADRUPED, friction=0.3) != first_rewards(QUADRUPED, friction=1.2)
    assert gym.make(HOVER, episode_steps=7).unwrapped.episode_steps == 7


def test_another_quadruped_urdf_is_loaded(gait_toml):
    urdf = gait_toml.parent.parent / "assets" / "industrial_quadruped.urdf"
    env = gym.make(QUADRUPED, urdf=urdf)
    aibo = gym.make(QUADRUPED)
    assert env.unwrapped.action_names != aibo.unwrapped.action_names
    assert not np.array_equal(env.action_space.high, aibo.action_space.high)


def test_a_third_party_quadruped_urdf_is_loaded_and_steps(test_data):
    # The corpus's ERS-7: its placeholder servo values and inertias are replaced by the
    # default config's, as in `kestrel gait`; its actions are its own joints.
    urdf = test_data / "urdf-corpus" / "aibo_ers7_dkotfis.urdf"
    caught = checker_warnings(QUADRUPED, urdf=urdf, episode_s=1.0)
    assert all(NOT_NORMALISED in w for w in caught), caught
    env = gym.make(QUADRUPED, urdf=urdf)
    assert env.unwrapped.action_names != gym.make(QUADRUPED).unwrapped.action_names
    obs, _ = env.reset(seed=0)
    middle = (env.action_space.low + env.action_space.high) / 2
    for _ in range(20):
        obs, reward, terminated, truncated, _ = env.step(middle.astype(env.action_space.dtype))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            break


def test_bad_arguments_raise_with_kestrel_messages(tmp_path):
    with pytest.raises(ValueError, match="robot.urdf"):
        gym.make(QUADRUPED, urdf=tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match=r"env\.wind\.kind"):
        gym.make(HOVER, wind="hurricane")
    with pytest.raises(ValueError, match=r"env\.gusts\.scalee"):
        gym.make(HOVER, gusts={"scalee": 1.0})
    with pytest.raises(ValueError, match=r"env\.friction"):
        gym.make(QUADRUPED, friction=(1.0, 0.5))
    env = gym.make(HOVER)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \[4\]"):
        env.step(np.zeros(3))
    env = gym.make(HOVER, episode_steps=1).unwrapped
    env.reset(seed=0)
    assert env.step(np.zeros(4))[3] is True
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))


def test_the_native_vector_env_runs_the_single_envs_episodes_and_autoresets():
    envs = gym.make_vec(QUADRUPED, num_envs=3, episode_s=0.1)
    assert isinstance(envs, QuadrupedWalkVecEnv)
    single = gym.make(QUADRUPED, episode_s=0.1)
    action = ((single.action_space.low + single.action_space.high) / 2).astype(np.float32)
    obs, _ = envs.reset(seed=20)
    steps = single.unwrapped.episode_steps
    batches = [envs.step(np.tile(action, (3, 1)))[:4] for _ in range(steps + 1)]
    for i in range(3):
        ref_obs, ref_rewards, _, ref_truncated, _ = play(single, 20 + i, action[None, :])
        np.testing.assert_array_equal(obs[i], ref_obs[0])
        np.testing.assert_array_equal([b[0][i] for b in batches[:steps]], ref_obs[1:])
        np.testing.assert_array_equal([b[1][i] for b in batches[:steps]], ref_rewards)
        assert [b[3][i] for b in batches[:steps]] == ref_truncated
    # The step after the last: every env reset (reward 0, not done), on its next scenario.
    after = batches[steps]
    assert not after[2].any() and not after[3].any() and (after[1] == 0).all()


def test_the_hover_vector_env_steps_in_rust_and_checks_shapes():
    envs = HelicopterHoverVecEnv(4, gusts=0.0, threads=2)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (4, 12) and obs.dtype == np.float64
    obs, rewards, terminated, truncated, _ = envs.step(np.tile([0.02, 0, 0, 0.23], (4, 1)))
    assert rewards.shape == (4,) and np.all(rewards == rewards[0])
    with pytest.raises(ValueError, match="actions"):
        envs.step(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="threads"):
        HelicopterHoverVecEnv(2, threads=0)
