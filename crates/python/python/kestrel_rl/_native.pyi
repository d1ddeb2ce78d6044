"""Type stubs of the native module (the Rust extension)."""

from collections.abc import Mapping
from os import PathLike
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str
WEAK_BASELINE: NDArray[np.float64]
ROLLOUT_METRICS: int

_Path = str | PathLike[str]
_Batch = tuple[NDArray[np.float64], NDArray[np.uint8], NDArray[np.uint64], NDArray[np.float64]]
_Explored = tuple[NDArray[np.float64], NDArray[np.float64], int]

def default_threads() -> int: ...

class _Task(Protocol):
    @classmethod
    def from_config(cls, path: _Path, overrides: Mapping[str, Any] | None = None) -> Any: ...
    @classmethod
    def from_toml(cls, text: str) -> Any: ...
    name: str
    dim: int
    param_names: list[str]
    initial: NDArray[np.float64]
    scales: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    config_toml: str
    held_out_episodes: int
    n_objectives: int
    def held_out_seeds(self, n: int) -> NDArray[np.uint64]: ...
    def evaluate(
        self, params: NDArray[np.float64], seeds: NDArray[np.uint64], threads: int | None = None
    ) -> NDArray[np.float64]: ...
    def heldout(
        self, params: ArrayLike, episodes: int | None = None, threads: int | None = None
    ) -> dict[str, Any]: ...
    def _rollouts(
        self,
        index: int,
        points: NDArray[np.float64],
        job_points: NDArray[np.uint64],
        job_seeds: NDArray[np.uint64],
        threads: int | None = None,
    ) -> _Batch: ...
    def _explore(
        self,
        index: int,
        params: NDArray[np.float64],
        scenario_seeds: NDArray[np.uint64],
        exploration_seeds: NDArray[np.uint64],
        sigma: float,
        threads: int | None = None,
    ) -> list[_Explored]: ...

class HoverTask(_Task):
    def gradient(
        self, params: ArrayLike, seeds: NDArray[np.uint64], threads: int | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

class GaitTask(_Task):
    def gait_targets(
        self, params: ArrayLike, seconds: float | None = None
    ) -> NDArray[np.float32]: ...
    def starting_posture(self, params: ArrayLike) -> NDArray[np.float32]: ...
    def replay_setup(self) -> dict[str, Any]: ...
    def play(
        self,
        targets: ArrayLike,
        initial: ArrayLike | None = None,
        friction: float | None = None,
    ) -> dict[str, Any]: ...

class HoverController:
    def __init__(self, params: ArrayLike) -> None: ...
    def act(self, observation: ArrayLike) -> NDArray[np.float64]: ...

class _Env(Protocol):
    def __init__(
        self,
        config: _Path | None = None,
        env: Mapping[str, Any] | None = None,
        urdf: _Path | None = None,
    ) -> None: ...
    def describe(self) -> dict[str, Any]: ...
    def reset(self, seed: int) -> NDArray[Any]: ...
    def step(self, action: ArrayLike) -> tuple[NDArray[Any], float, bool, bool, dict[str, Any]]: ...
    def render(self, width: int, height: int) -> NDArray[np.uint8]: ...
    def _reference_episode(
        self, seed: int, actions: ArrayLike
    ) -> tuple[NDArray[Any], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]: ...
    def _rust_seconds(self, steps: int, action: ArrayLike) -> float: ...

class HoverEnv(_Env): ...
class QuadrupedEnv(_Env): ...

class _VecEnv(Protocol):
    def __init__(
        self,
        num_envs: int,
        config: _Path | None = None,
        env: Mapping[str, Any] | None = None,
        urdf: _Path | None = None,
        threads: int | None = None,
    ) -> None: ...
    def describe(self) -> dict[str, Any]: ...
    def reset(self, seeds: NDArray[np.uint64]) -> NDArray[Any]: ...
    def step(
        self, actions: ArrayLike
    ) -> tuple[NDArray[Any], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_]]: ...
    def render(self, width: int, height: int) -> NDArray[np.uint8]: ...

class HoverVecEnv(_VecEnv): ...
class QuadrupedVecEnv(_VecEnv): ...

def search(
    config: _Path | None,
    out: _Path | None,
    overrides: Mapping[str, Any] | None = None,
    threads: int | None = None,
    evaluator: Any = None,
    force: bool = False,
    quiet: bool = True,
    resume: _Path | None = None,
) -> str: ...
