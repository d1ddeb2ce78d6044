"""A quadruped of two-joint legs (hip pitch and knee, no abduction) from Python: its spaces
are its 8 actuated joints, with no slot for the abduction it does not have."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import kestrel_rl
import numpy as np
import pytest
from kestrel_rl.envs import QuadrupedWalkEnv, QuadrupedWalkVecEnv

QUADRUPED = "kestrel/QuadrupedWalk-v0"
#: kestrel's own fixture (crates/sim's tests use it too).
TWO_JOINT = (
    Path(__file__).resolve().parents[2] / "sim" / "tests" / "fixtures" / "two_joint_quadruped.urdf"
)
#: The fixture's joints in leg order (front-left, front-right, rear-left, rear-right), body
#: outwards, and their limits as the file gives them.
JOINTS = [f"{leg}_{joint}" for leg in ("FL", "FR", "RL", "RR") for joint in ("hip", "knee")]
LOW = np.array([-1.5, -2.6] * 4, dtype=np.float32)
HIGH = np.array([1.5, -0.2] * 4, dtype=np.float32)
TORSO = ["qx", "qy", "qz", "qw", "wx", "wy", "wz", "vx", "vy", "vz"]


def two_joint(**kwargs) -> gym.Env:
    return gym.make(QUADRUPED, urdf=TWO_JOINT, **kwargs)


def test_the_spaces_are_the_actuated_joints_and_the_torso():
    env = two_joint()
    assert env.action_space.shape == (8,) and env.observation_space.shape == (2 * 8 + 10,)
    assert env.unwrapped.action_names == JOINTS
    names = env.unwrapped.observation_names
    assert names == [f"q_{j}" for j in JOINTS] + [f"qd_{j}" for j in JOINTS] + TORSO
    np.testing.assert_array_equal(env.action_space.low, LOW)
    np.testing.assert_array_equal(env.action_space.high, HIGH)
    # Every entry unbounded but the unit quaternion's.
    high = env.observation_space.high
    np.testing.assert_array_equal(high[16:20], 1.0)
    assert np.all(high[:16] > 1e30) and np.all(high[20:] > 1e30)
    np.testing.assert_array_equal(env.observation_space.low, -high)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (26,) and obs.dtype == np.float32 and obs in env.observation_space


def test_an_eight_wide_action_moves_the_joints_towards_it():
    env = two_joint(episode_s=1.0)
    start, _ = env.reset(seed=0)
    # Each joint's target a quarter of its range away from where it stands, inside its limits.
    quarter = 0.25 * (HIGH - LOW)
    target = np.where(start[:8] + quarter <= HIGH, start[:8] + quarter, start[:8] - quarter)
    speeds = []
    for _ in range(30):
        obs, _, terminated, _, _ = env.step(target.astype(np.float32))
        speeds.append(np.abs(obs[8:16]))
        assert not terminated
    before, after = np.abs(start[:8] - target), np.abs(obs[:8] - target)
    assert np.all(after < 0.5 * before), (before, after)
    assert np.all(np.max(speeds, axis=0) > 0.1), "every joint's speed is observed"


def test_seeded_episodes_repeat_and_are_the_rust_episodes_step_for_step():
    env = two_joint(episode_s=0.3, terrain="rough", friction=(0.6, 0.9))
    rng = np.random.default_rng(5)
    wander = np.cumsum(0.01 * (HIGH - LOW) * rng.uniform(-1, 1, (30, 8)), axis=0)
    actions = (0.5 * (LOW + HIGH) + wander).astype(np.float32)

    def episode(seed):
        observations = [env.reset(seed=seed)[0]]
        rewards = []
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(a)
            observations.append(obs)
            rewards.append(reward)
            if terminated or truncated:
                break
        return np.array(observations), np.array(rewards)

    obs, rewards = episode(3)
    again, again_rewards = episode(3)
    np.testing.assert_array_equal(obs, again)
    np.testing.assert_array_equal(rewards, again_rewards)
    assert not np.array_equal(obs, episode(4)[0])
    ref_obs, ref_rewards, _, _ = env.unwrapped._sim._reference_episode(3, actions)
    np.testing.assert_array_equal(obs, ref_obs)
    np.testing.assert_array_equal(rewards, ref_rewards)


def test_a_twelve_wide_action_is_refused_naming_the_shape():
    env = two_joint()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \[8\] \(got \[12\]\)"):
        env.step(np.zeros(12, np.float32))
    normal = two_joint(normalize_actions=True)
    normal.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \[8\] \(got \[12\]\)"):
        normal.step(np.zeros(12, np.float32))
    with pytest.raises(ValueError, match=r"actions must have shape \[N, 8\] \(got \[1, 12\]\)"):
        env.unwrapped._sim._reference_episode(0, np.zeros((1, 12), np.float32))
    envs = QuadrupedWalkVecEnv(2, urdf=TWO_JOINT, threads=1)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \[N, 8\] \(got \[2, 12\]\)"):
        envs.step(np.zeros((2, 12), np.float32))
    scaled = QuadrupedWalkVecEnv(2, urdf=TWO_JOINT, threads=1, normalize_actions=True)
    scaled.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions must have shape \[N, 8\] \(got \[2, 12\]\)"):
        scaled.step(np.zeros((2, 12), np.float32))


def test_normalised_actions_map_onto_the_eight_joints_limits():
    physical = two_joint(episode_s=0.2)
    normal = two_joint(episode_s=0.2, normalize_actions=True)
    assert normal.action_space.shape == (8,) and np.all(normal.action_space.high == 1)
    physical.reset(seed=1)
    normal.reset(seed=1)
    for u in np.random.default_rng(0).uniform(-1, 1, (10, 8)).astype(np.float32):
        target = (LOW + HIGH) / 2 + (HIGH - LOW) / 2 * u
        np.testing.assert_array_equal(normal.step(u)[0], physical.step(target)[0])


def test_the_vector_env_runs_the_single_envs_episodes():
    envs = QuadrupedWalkVecEnv(3, urdf=TWO_JOINT, episode_s=0.1, threads=2)
    assert envs.single_action_space.shape == (8,) and envs.action_space.shape == (3, 8)
    assert envs.single_observation_space.shape == (26,)
    single = QuadrupedWalkEnv(urdf=TWO_JOINT, episode_s=0.1)
    action = (0.5 * (LOW + HIGH)).astype(np.float32)
    obs, _ = envs.reset(seed=7)
    assert obs.shape == (3, 26)
    rows = [envs.step(np.tile(action, (3, 1)))[0] for _ in range(single.episode_steps)]
    for i in range(3):
        expected = [single.reset(seed=7 + i)[0]]
        expected += [single.step(action)[0] for _ in range(single.episode_steps)]
        np.testing.assert_array_equal([obs[i], *(r[i] for r in rows)], expected)


def test_a_frame_is_drawn():
    env = two_joint(render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 0


@pytest.fixture(scope="module")
def gait_task(gait_toml):
    overrides = {"robot.urdf": str(TWO_JOINT), "env.episode_s": 0.5}
    return kestrel_rl.GaitTask.from_config(gait_toml, overrides=overrides)


def test_the_gait_s_targets_and_replay_are_in_the_env_s_joint_order(gait_task):
    setup = gait_task.replay_setup()
    assert [s["joint"] for s in setup["servos"]] == JOINTS
    targets = gait_task.gait_targets(gait_task.initial)
    assert targets.shape == (50, 8) and targets.dtype == np.float32
    np.testing.assert_array_equal(targets[0], gait_task.starting_posture(gait_task.initial))
    assert np.all(targets >= LOW) and np.all(targets <= HIGH)
    played = gait_task.play(targets)
    assert played["joint_positions"].shape == (51, 8)
    # The servos follow the gait: the knees' angles track their targets.
    knees = slice(1, 8, 2)
    error = np.abs(played["joint_positions"][1:, knees] - targets[:, knees])
    assert error.mean() < 0.2, error.mean()
    with pytest.raises(ValueError, match=r"targets must have shape \[N, 8\] \(got \[50, 12\]\)"):
        gait_task.play(np.zeros((50, 12), np.float32))
    with pytest.raises(ValueError, match=r"initial must have shape \[8\]"):
        gait_task.play(targets, initial=np.zeros(12, np.float32))


def test_the_gait_replays_in_mujoco(gait_task):
    pytest.importorskip("mujoco")
    from kestrel_rl import mujoco as replay

    comparison = replay.compare(gait_task, gait_task.initial, seconds=0.3, stand_s=0.3)
    assert comparison.kestrel.steps == comparison.mujoco.steps == 30
    assert comparison.height_ratio == pytest.approx(1.0, abs=0.05), comparison
