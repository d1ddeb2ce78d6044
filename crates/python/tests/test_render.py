"""Rendering and normalised actions: frames drawn in Rust for both environments and their
vector versions, videos through Gymnasium's RecordVideo, and [-1, 1] actions."""

from __future__ import annotations

import importlib.util
import warnings

import gymnasium as gym
import kestrel_rl  # noqa: F401  (registers the environments)
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

HOVER = "kestrel/HelicopterHover-v0"
QUADRUPED = "kestrel/QuadrupedWalk-v0"
SHORT = {HOVER: {"episode_steps": 20}, QUADRUPED: {"episode_s": 0.2}}
TORSO = np.array([0xD9, 0x82, 0x2B])  # the replay's torso (and airframe) colour


def checker_warnings(env_id: str, **kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id, **kwargs).unwrapped)
    return [str(w.message) for w in caught]


def torso_pixels(frame: np.ndarray) -> int:
    """Pixels at a Lambert shade (0.35 to 1) of the torso colour."""
    shades = np.linspace(0.35, 1.0, 27)[:, None] * TORSO
    near = np.abs(frame[:, :, None, :].astype(int) - shades[None, None]).max(axis=-1) <= 12
    return int(near.any(axis=-1).sum())


@pytest.mark.parametrize("env_id", [HOVER, QUADRUPED])
def test_check_env_passes_rendering_rgb_arrays(env_id):
    caught = checker_warnings(env_id, render_mode="rgb_array", **SHORT[env_id])
    # The quadruped's physical actions are joint angles: the one warning it may raise.
    assert all("symmetric and normalized" in w for w in caught), caught


@pytest.mark.parametrize("env_id", [HOVER, QUADRUPED])
def test_normalised_actions_pass_check_env_without_any_warning(env_id):
    assert checker_warnings(env_id, normalize_actions=True, **SHORT[env_id]) == []


def test_normalised_actions_map_affinely_onto_the_joint_limits():
    physical = gym.make(QUADRUPED, episode_s=0.3)
    normal = gym.make(QUADRUPED, episode_s=0.3, normalize_actions=True)
    low, high = physical.action_space.low, physical.action_space.high
    assert np.all(normal.action_space.low == -1) and np.all(normal.action_space.high == 1)
    assert normal.action_space.dtype == np.float32
    assert np.any(low != -high), "the joint limits are asymmetric: the map is not a scale"
    assert normal.unwrapped.physical_action_space == physical.action_space
    rng = np.random.default_rng(0)
    physical.reset(seed=4)
    normal.reset(seed=4)
    for u in [-np.ones(12), np.ones(12), *rng.uniform(-1, 1, (20, 12))]:
        u = u.astype(np.float32)
        target = (low + high) / 2 + (high - low) / 2 * u
        # -1 is the lower limit, 1 the upper; each step is the physical step it stands for.
        a = normal.step(u)
        b = physical.step(target.astype(np.float32))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1] == b[1]
    np.testing.assert_allclose((low + high) / 2 + (high - low) / 2 * -1, low, rtol=1e-6)


def test_the_hover_s_normalised_actions_are_its_physical_ones():
    env = gym.make(HOVER, normalize_actions=True, episode_steps=30)
    plain = gym.make(HOVER, episode_steps=30)
    env.reset(seed=1)
    plain.reset(seed=1)
    for _ in range(30):
        u = np.array([0.02, -0.01, 0.0, 0.23])
        np.testing.assert_array_equal(env.step(u)[0], plain.step(u)[0])


@pytest.mark.parametrize("env_id", [HOVER, QUADRUPED])
def test_frames_show_the_robot_at_the_size_asked(env_id):
    env = gym.make(env_id, render_mode="rgb_array", **SHORT[env_id])
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    assert torso_pixels(frame) > 480 * 480 // 200
    small = gym.make(env_id, render_mode="rgb_array", width=320, height=200, **SHORT[env_id])
    small.reset(seed=0)
    assert small.render().shape == (200, 320, 3)
    assert env.metadata["render_fps"] == {HOVER: 10.0, QUADRUPED: 100.0}[env_id]


def test_the_quadruped_s_frames_change_as_it_moves_and_rendering_leaves_the_episode_alone():
    drawn = gym.make(QUADRUPED, render_mode="rgb_array", width=96, height=96, episode_s=0.5)
    plain = gym.make(QUADRUPED, episode_s=0.5)
    a = drawn.reset(seed=2)[0]
    b = plain.reset(seed=2)[0]
    first = drawn.render()
    rng = np.random.default_rng(1)
    space = plain.action_space
    for _ in range(40):
        action = rng.uniform(space.low, space.high).astype(np.float32)
        a = drawn.step(action)[0]
        drawn.render()
        b = plain.step(action)[0]
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(drawn.render(), first)


@pytest.mark.parametrize("env_id", [HOVER, QUADRUPED])
def test_a_vector_env_renders_one_frame_per_environment(env_id):
    envs = gym.make_vec(env_id, num_envs=3, render_mode="rgb_array", width=64, height=48,
                        **SHORT[env_id])
    envs.reset(seed=10)
    frames = envs.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in frames)
    # Environment i is the single env on scenario 10 + i, drawn alike.
    single = gym.make(env_id, render_mode="rgb_array", width=64, height=48, **SHORT[env_id])
    for i, frame in enumerate(frames):
        single.reset(seed=10 + i)
        np.testing.assert_array_equal(frame, single.render())
    assert gym.make_vec(env_id, num_envs=2).render() is None


def test_unsupported_render_modes_and_sizes_are_refused():
    with pytest.raises(ValueError, match="render_mode='bogus'"):
        gym.make(HOVER, render_mode="bogus")
    with pytest.raises(ValueError, match="width=0"):
        gym.make(QUADRUPED, render_mode="rgb_array", width=0)
    with pytest.raises(ValueError, match="height"):
        gym.make_vec(HOVER, num_envs=2, render_mode="rgb_array", height=-3)
    with pytest.raises(ValueError, match="render_mode='human'"):
        gym.make_vec(HOVER, num_envs=2, render_mode="human")


def test_human_mode_shows_frames_in_a_window(monkeypatch):
    if importlib.util.find_spec("pygame") is None:
        pytest.skip("render_mode='human' needs pygame (pip install pygame)")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # a window without a screen
    env = gym.make(QUADRUPED, render_mode="human", width=64, height=64, episode_s=0.05)
    env.reset(seed=0)
    assert env.step(env.action_space.sample())[0].shape == (34,)
    assert env.render() is None
    env.close()


@pytest.mark.parametrize("env_id", [HOVER, QUADRUPED])
def test_record_video_writes_a_playable_video(env_id, tmp_path):
    if importlib.util.find_spec("moviepy") is None:
        pytest.skip("RecordVideo needs moviepy (pip install 'gymnasium[other]' or moviepy)")
    from gymnasium.wrappers import RecordVideo
    from moviepy import VideoFileClip

    env = gym.make(env_id, render_mode="rgb_array", width=160, height=120, **SHORT[env_id])
    folder = tmp_path / "videos"
    env = RecordVideo(env, str(folder), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1, list(folder.iterdir())
    with VideoFileClip(str(videos[0])) as clip:
        assert clip.size == [160, 120]
        fps = env.metadata["render_fps"]
        # The reset's frame and one per step.
        assert clip.duration == pytest.approx((steps + 1) / fps, abs=1.5 / fps)
        assert torso_pixels(clip.get_frame(0)) > 0
