"""Steps per second of `kestrel/QuadrupedWalk-v0` from Python against the Rust env itself.

Both sides step the same environment (the bundled Aibo, the default config) with the same
action (the middle of the joint ranges, a standing posture), resetting with seeds 0, 1,
2, ... as episodes end. Python goes through `gymnasium.make` and `env.step`; Rust runs the
same loop in the same process (`_rust_seconds`). Rounds alternate between the two, so that
load from other processes falls on both alike; the figures are the medians, and the ratio
is the median of each round's own ratio.

    python crates/python/examples/bench_quadruped.py [--steps 4000] [--rounds 7]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import kestrel_rl  # noqa: F401  (registers the environments)
import numpy as np


def python_seconds(env: gym.Env, action: np.ndarray, steps: int) -> float:
    seed = 0
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            seed += 1
            env.reset(seed=seed)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000, help="control steps per round")
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()

    env = gym.make("kestrel/QuadrupedWalk-v0")
    space = env.action_space
    action = ((space.low + space.high) / 2).astype(np.float32)
    native = env.unwrapped._sim
    python_seconds(env, action, 200)  # warm up both paths
    native._rust_seconds(200, action)

    rust_rates, python_rates, ratios = [], [], []
    for _ in range(args.rounds):
        rust = args.steps / native._rust_seconds(args.steps, action)
        python = args.steps / python_seconds(env, action, args.steps)
        rust_rates.append(rust)
        python_rates.append(python)
        ratios.append(python / rust)
    print(
        json.dumps(
            {
                "steps_per_round": args.steps,
                "rounds": args.rounds,
                "rust_steps_per_s": round(statistics.median(rust_rates)),
                "python_steps_per_s": round(statistics.median(python_rates)),
                "ratio": round(statistics.median(ratios), 3),
                "ratios": [round(r, 3) for r in ratios],
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
