"""Frames per second of ``render()`` for both environments, and their stepping rate with and
without rendering.

For each environment id, in alternating rounds (so that load from other processes falls on
all alike): control steps per second of an env made without a render mode, of one made
with ``render_mode="rgb_array"`` that is never asked for a frame (making it render-capable
costs a step nothing: frames are drawn only when asked for), and of one that renders after
every step; and ``render()`` calls per second alone. The figures are medians over rounds;
``not_rendering_ratio`` is the median of each round's own ratio of the render-capable
env's step rate to the plain one's.

    python crates/python/examples/bench_render.py [--steps 3000] [--frames 30] [--rounds 5] [--size 480]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import kestrel_rl  # noqa: F401  (registers the environments)
import numpy as np

IDS = ("kestrel/HelicopterHover-v0", "kestrel/QuadrupedWalk-v0")


def steps_per_s(env: gym.Env, action: np.ndarray, steps: int, render: bool) -> float:
    seed = 0
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if render:
            env.render()
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
    return steps / (time.perf_counter() - start)


def frames_per_s(env: gym.Env, frames: int) -> float:
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(frames):
        env.render()
    return frames / (time.perf_counter() - start)


def bench(env_id: str, steps: int, frames: int, rounds: int, size: int) -> dict[str, object]:
    plain = gym.make(env_id)
    capable = gym.make(env_id, render_mode="rgb_array", width=size, height=size)
    drawing = gym.make(env_id, render_mode="rgb_array", width=size, height=size)
    space = plain.action_space
    action = ((space.low + space.high) / 2).astype(space.dtype)
    for env in (plain, capable, drawing):  # warm up every path
        steps_per_s(env, action, 20, render=env is drawing)
    rates: dict[str, list[float]] = {k: [] for k in ("plain", "capable", "drawing", "fps")}
    ratios = []
    for _ in range(rounds):
        rates["plain"].append(steps_per_s(plain, action, steps, render=False))
        rates["capable"].append(steps_per_s(capable, action, steps, render=False))
        rates["drawing"].append(steps_per_s(drawing, action, frames, render=True))
        rates["fps"].append(frames_per_s(drawing, frames))
        ratios.append(rates["capable"][-1] / rates["plain"][-1])
    median = {k: round(statistics.median(v), 1) for k, v in rates.items()}
    return {
        "size": f"{size}x{size}",
        "render_fps": median["fps"],
        "steps_per_s_no_render_mode": median["plain"],
        "steps_per_s_rgb_array_not_rendering": median["capable"],
        "steps_per_s_rendering_every_step": median["drawing"],
        "not_rendering_ratio": round(statistics.median(ratios), 3),
        "ratios": [round(r, 3) for r in ratios],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="control steps per round")
    parser.add_argument("--frames", type=int, default=30, help="frames drawn per round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--size", type=int, default=480, help="frame width and height")
    args = parser.parse_args()
    report = {
        env_id: bench(env_id, args.steps, args.frames, args.rounds, args.size) for env_id in IDS
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
