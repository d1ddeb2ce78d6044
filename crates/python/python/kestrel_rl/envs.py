"""Gymnasium environments over kestrel's rapier simulators.

- :class:`HelicopterHoverEnv` (``kestrel/HelicopterHover-v0``): the published XCell hover
  model flown as one rapier rigid body. Observation: the 12 hover state errors (body
  velocity, body-frame position error, body rate, attitude quaternion x, y, z), float64,
  clipped as published. Action: aileron, elevator, rudder, collective in [-1, 1]. Reward: the
  published per-step reward (minus the squared errors). Terminated on a crash (its step
  scored with the crash penalty for every step left), truncated at the episode length.
- :class:`QuadrupedWalkEnv` (``kestrel/QuadrupedWalk-v0``): a URDF or MJCF quadruped (the
  bundled Aibo by default) as a rapier multibody with PD servos. Its joints are its ``n``
  actuated leg joints: 12 for legs of three joints (abduction, hip pitch, knee), 8 for legs
  of two (hip pitch and knee, no abduction). Observation (``2 n + 10``): ``n`` joint angles,
  ``n`` joint speeds, torso orientation quaternion (x, y, z, w), torso angular and linear
  velocity, float32. Action (``n``): joint position targets within the joint limits
  (leg-major, front-left, front-right, hind-left, hind-right; body outwards; named in
  ``action_names`` as the robot file names the joints), driven through the servo
  model (its velocity reference is the targets' rate from one step to the next, capped at
  the no-load speed: an agent that moves its targets smoothly is tracked closely, and
  independent noise on every step's targets becomes velocity commands; ``env={"servo":
  {"velocity_feedforward": False}}`` makes it a position-only servo). Reward: forward
  progress (m) per control step.
  Terminated on a fall, truncated at the episode length.

Both step in Rust with the GIL released. ``render_mode="rgb_array"`` draws the robot on the
CPU (its collision shapes, flat-shaded, on a ground grid, the camera following it) into a
``uint8 [height, width, 3]`` frame, ``width`` x ``height`` pixels (480 x 480 by default);
``"human"`` shows the frames in a pygame window where pygame and a display exist. Stepping
does no drawing unless a frame is asked for. ``normalize_actions=True`` makes the action
space [-1, 1] in every component, mapped affinely onto the physical limits (-1 the lower
limit, 1 the upper; ``kestrel_rl._actions``); the default is the physical space. ``reset(seed=s)`` runs scenario ``s`` of the Rust
environment (its gusts and wind, or terrain and friction), so a seeded episode is the Rust
episode step for step; ``reset()`` without a seed draws the scenario seed from the
environment's ``np_random``. The vector classes step all their environments in Rust on a
rayon pool (``gymnasium.make_vec``'s default for these ids).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from os import PathLike
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from ._actions import ActionScale
from ._view import DEFAULT_SIZE, Window, check_render, render_modes

__all__ = [
    "HelicopterHoverEnv",
    "HelicopterHoverVecEnv",
    "QuadrupedWalkEnv",
    "QuadrupedWalkVecEnv",
]

Path = str | PathLike[str]
SEED_BOUND = 2**63  # scenario seeds drawn from np_random lie in [0, 2**63)


def _section(value: Any, scalar_key: str) -> dict[str, Any]:
    """A settings table from a keyword: a dict as it is, a scalar as ``{scalar_key: value}``."""
    if isinstance(value, Mapping):
        return dict(value)
    return {scalar_key: value}


def hover_settings(
    env: Mapping[str, Any] | None,
    wind: str | Mapping[str, Any] | None,
    gusts: float | Mapping[str, Any] | None,
    episode_steps: int | None,
) -> dict[str, Any]:
    """The ``[env]`` keys the hover keywords stand for, over ``env``."""
    settings = dict(env or {})
    if wind is not None:
        settings["wind"] = _section(wind, "kind")
    if gusts is not None:
        settings["gusts"] = _section(gusts, "scale")
    if episode_steps is not None:
        settings["episode_steps"] = episode_steps
    return settings


def quadruped_settings(
    env: Mapping[str, Any] | None,
    terrain: str | Mapping[str, Any] | None,
    friction: float | Sequence[float] | None,
    episode_s: float | None,
) -> dict[str, Any]:
    """The ``[env]`` keys the quadruped keywords stand for, over ``env``."""
    settings = dict(env or {})
    if terrain is not None:
        settings["terrain"] = _section(terrain, "kind")
    if friction is not None:
        pair = [friction, friction] if np.isscalar(friction) else list(friction)  # type: ignore[arg-type]
        settings["friction"] = [float(f) for f in pair]
    if episode_s is not None:
        settings["episode_s"] = episode_s
    return settings


def _spaces(described: dict[str, Any], dtype: type) -> tuple[spaces.Box, spaces.Box]:
    observation = spaces.Box(
        described["observation_low"], described["observation_high"], dtype=dtype
    )
    action = spaces.Box(described["action_low"], described["action_high"], dtype=dtype)
    return observation, action


def _fps(described: dict[str, Any]) -> float:
    """The control rate, Hz: the quadruped's control period is a float32 (0.01 s is
    0.0099999998 s), rounded back to the rate it was set as."""
    return float(f"{described['control_hz']:.6g}")


class _KestrelEnv(gym.Env):
    """What both single environments share: a native environment, seeded resets, frames
    drawn in Rust, and the optional normalised action space."""

    #: Every mode an env may offer; an instance's ``metadata`` lists those it can honour on
    #: this machine (``"human"`` needs pygame and a display).
    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"]}
    _dtype: type = np.float64

    def __init__(
        self,
        native: Any,
        render_mode: str | None,
        width: int,
        height: int,
        normalize_actions: bool,
    ) -> None:
        modes = render_modes()
        check_render(render_mode, modes, width, height)
        self.render_mode = render_mode
        #: The frame size ``render()`` draws, pixels.
        self.width, self.height = int(width), int(height)
        self._sim = native
        described = native.describe()
        # One frame per control step of simulated time.
        self.metadata = {"render_modes": modes, "render_fps": _fps(described)}
        self.observation_space, physical = _spaces(described, self._dtype)
        #: The physical action space (joint angles, controls) whatever ``action_space`` is.
        self.physical_action_space: spaces.Box = physical
        self._scale = ActionScale(physical) if normalize_actions else None
        self.action_space = self._scale.space if self._scale else physical
        #: Control steps in one episode (it is truncated after the last).
        self.episode_steps: int = described["episode_steps"]
        #: The observation's entries by name.
        self.observation_names: list[str] = described["observation_names"]
        #: The action's entries by name.
        self.action_names: list[str] = described["action_names"]
        self._window = Window(type(self).__name__, _fps(described))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode on scenario ``seed`` (drawn from ``np_random`` if ``None``).

        ``info["seed"]`` is the scenario seed the episode runs.
        """
        super().reset(seed=seed)
        scenario = int(self.np_random.integers(SEED_BOUND)) if seed is None else seed
        observation = self._sim.reset(scenario)
        if self.render_mode == "human":
            self.render()
        return observation, {"seed": scenario}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control step; ``info`` holds the episode's outcome when it ends."""
        if self._scale is not None:
            action = self._scale.physical(action)
        result = self._sim.step(action)
        if self.render_mode == "human":
            self.render()
        return result

    def render(self) -> np.ndarray | None:
        """The robot now: an RGB ``uint8 [height, width, 3]`` frame (``"rgb_array"``), or
        shown in the window (``"human"``, returning ``None``); ``None`` without a mode."""
        if self.render_mode is None:
            return None
        frame = self._sim.render(self.width, self.height)
        if self.render_mode == "human":
            self._window.show(frame)
            return None
        return frame

    def close(self) -> None:
        self._window.close()
        super().close()


class HelicopterHoverEnv(_KestrelEnv):
    """The hover task's environment (``kestrel/HelicopterHover-v0``).

    Args:
        config: a hover config (``configs/hover.toml``) whose ``[env]`` and ``[robot]`` to
            start from; default: the published defaults and the bundled helicopter.
        wind: ``"none"``, ``"constant"``, ``"sinusoidal"``, or a dict of ``[env.wind]`` keys.
        gusts: the gust scale (1: the published gusts, 0: calm), or a dict of
            ``[env.gusts]`` keys.
        episode_steps: control steps per episode (10 per second).
        urdf: the helicopter's URDF.
        env: any other ``[env]`` keys (``{"crash": {"max_tilt_deg": 45}}``).
        render_mode: ``None``, ``"rgb_array"`` or ``"human"`` (see the module).
        width, height: the frame size ``render()`` draws, pixels.
        normalize_actions: actions in [-1, 1] (already the hover's physical space).
    """

    _dtype = np.float64

    def __init__(
        self,
        config: Path | None = None,
        *,
        wind: str | Mapping[str, Any] | None = None,
        gusts: float | Mapping[str, Any] | None = None,
        episode_steps: int | None = None,
        urdf: Path | None = None,
        env: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        normalize_actions: bool = False,
    ) -> None:
        settings = hover_settings(env, wind, gusts, episode_steps)
        native = _native.HoverEnv(config, settings, urdf)
        super().__init__(native, render_mode, width, height, normalize_actions)


class QuadrupedWalkEnv(_KestrelEnv):
    """The gait task's environment (``kestrel/QuadrupedWalk-v0``).

    Args:
        config: a gait config (``configs/gait.toml``) whose ``[env]`` and ``[robot]`` to
            start from; default: the defaults and the bundled Aibo.
        urdf: the quadruped's URDF or MJCF file (four legs of three joints, or of two: the
            spaces are then its 8 actuated joints').
        terrain: ``"flat"``, ``"rough"``, or a dict of ``[env.terrain]`` keys
            (``{"kind": "rough", "amplitude_m": 0.02}``).
        friction: the ground's friction, or a ``(low, high)`` range drawn per scenario.
        episode_s: seconds per episode (100 control steps per second by default).
        env: any other ``[env]`` keys (``{"kp": 10.0, "fall": {"max_tilt_deg": 45}}``).
        render_mode: ``None``, ``"rgb_array"`` or ``"human"`` (see the module).
        width, height: the frame size ``render()`` draws, pixels.
        normalize_actions: actions in [-1, 1], mapped affinely onto the joint limits.
    """

    _dtype = np.float32

    def __init__(
        self,
        config: Path | None = None,
        *,
        urdf: Path | None = None,
        terrain: str | Mapping[str, Any] | None = None,
        friction: float | Sequence[float] | None = None,
        episode_s: float | None = None,
        env: Mapping[str, Any] | None = None,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        normalize_actions: bool = False,
    ) -> None:
        settings = quadruped_settings(env, terrain, friction, episode_s)
        native = _native.QuadrupedEnv(config, settings, urdf)
        super().__init__(native, render_mode, width, height, normalize_actions)


class _KestrelVecEnv(VectorEnv):
    """What both vector environments share: a native vector, next-step autoreset.

    Environment ``i`` of ``reset(seed=s)`` runs scenario ``s + i``; when an episode ends, the
    next step resets that environment (ignoring its action, reward 0) on the scenario that
    follows its last one (``splitmix64`` of it). With ``render_mode="rgb_array"``,
    ``render()`` returns one frame per environment (a tuple, as Gymnasium's vector API
    expects; ``gymnasium.wrappers.vector.RecordVideo`` and ``HumanRendering`` tile them),
    drawn in Rust in parallel.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["rgb_array"],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    _dtype: type = np.float64

    def __init__(
        self,
        native: Any,
        num_envs: int,
        max_episode_steps: int | None,
        render_mode: str | None,
        width: int,
        height: int,
        normalize_actions: bool,
    ) -> None:
        if max_episode_steps is not None:
            raise ValueError(
                "max_episode_steps: set the episode length with episode_steps= (hover) or "
                "episode_s= (quadruped)"
            )
        check_render(render_mode, self.metadata["render_modes"], width, height)
        self._sim = native
        self.num_envs = num_envs
        described = native.describe()
        self.metadata = {**self.metadata, "render_fps": _fps(described)}
        self.single_observation_space, physical = _spaces(described, self._dtype)
        self._scale = ActionScale(physical, batched=True) if normalize_actions else None
        self.single_action_space = self._scale.space if self._scale else physical
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.episode_steps: int = described["episode_steps"]
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every environment: ``seed`` an int (environment i gets ``seed + i``), one
        seed per environment, or ``None`` (drawn from ``np_random``)."""
        if seed is None or isinstance(seed, int):
            super().reset(seed=seed)
        if seed is None:
            seeds = self.np_random.integers(SEED_BOUND, size=self.num_envs).astype(np.uint64)
        elif isinstance(seed, int):
            seeds = np.arange(self.num_envs, dtype=np.uint64) + np.uint64(seed)
        else:
            seeds = np.asarray(seed, dtype=np.uint64)
        return self._sim.reset(seeds), {}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._scale is not None:
            actions = self._scale.physical(actions)
        observations, rewards, terminated, truncated = self._sim.step(actions)
        return observations, rewards, terminated, truncated, {}

    def render(self) -> tuple[np.ndarray, ...] | None:
        """Every environment's robot now: one RGB ``uint8 [height, width, 3]`` frame each
        (``None`` without a render mode)."""
        if self.render_mode is None:
            return None
        return tuple(self._sim.render(self.width, self.height))


class HelicopterHoverVecEnv(_KestrelVecEnv):
    """``num_envs`` hover environments stepped together in Rust on ``threads`` workers
    (default: one per core); the other arguments as :class:`HelicopterHoverEnv`'s
    (``render_mode`` ``None`` or ``"rgb_array"``)."""

    _dtype = np.float64

    def __init__(
        self,
        num_envs: int,
        config: Path | None = None,
        *,
        wind: str | Mapping[str, Any] | None = None,
        gusts: float | Mapping[str, Any] | None = None,
        episode_steps: int | None = None,
        urdf: Path | None = None,
        env: Mapping[str, Any] | None = None,
        threads: int | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        normalize_actions: bool = False,
    ) -> None:
        settings = hover_settings(env, wind, gusts, episode_steps)
        native = _native.HoverVecEnv(num_envs, config, settings, urdf, threads)
        super().__init__(
            native, num_envs, max_episode_steps, render_mode, width, height, normalize_actions
        )


class QuadrupedWalkVecEnv(_KestrelVecEnv):
    """``num_envs`` quadruped environments stepped together in Rust on ``threads`` workers
    (default: one per core); the other arguments as :class:`QuadrupedWalkEnv`'s
    (``render_mode`` ``None`` or ``"rgb_array"``)."""

    _dtype = np.float32

    def __init__(
        self,
        num_envs: int,
        config: Path | None = None,
        *,
        urdf: Path | None = None,
        terrain: str | Mapping[str, Any] | None = None,
        friction: float | Sequence[float] | None = None,
        episode_s: float | None = None,
        env: Mapping[str, Any] | None = None,
        threads: int | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        normalize_actions: bool = False,
    ) -> None:
        settings = quadruped_settings(env, terrain, friction, episode_s)
        native = _native.QuadrupedVecEnv(num_envs, config, settings, urdf, threads)
        super().__init__(
            native, num_envs, max_episode_steps, render_mode, width, height, normalize_actions
        )
