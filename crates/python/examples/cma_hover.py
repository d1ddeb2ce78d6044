"""Tune the hover controller with CMA-ES (the `cma` package from PyPI).

Every generation is one batch: the population's parameter vectors, each flown on the same
fixed scenarios (PEGASUS: common random numbers make the comparison between candidates
fair), evaluated in Rust on all cores with `HoverTask.evaluate`. The result is scored on
held-out scenarios as `kestrel eval` would.

    pip install cma
    python crates/python/examples/cma_hover.py [--generations 30] [--episodes 4]
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import kestrel_rl
import numpy as np

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # cma warns that matplotlib is missing
    import cma

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "hover.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--episodes", type=int, default=4, help="scenarios per candidate")
    parser.add_argument("--popsize", type=int, default=16)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    task = kestrel_rl.HoverTask.from_config(CONFIG)
    scenarios = np.arange(args.episodes, dtype=np.uint64)  # fixed: the same every generation
    scale = task.scales

    def costs(candidates: np.ndarray) -> np.ndarray:
        """Mean cost of each candidate (CMA-ES searches in units of the parameter scales)."""
        params = task.initial + np.repeat(candidates, args.episodes, axis=0) * scale
        seeds = np.tile(scenarios, len(candidates))
        returns = task.evaluate(params, seeds).reshape(len(candidates), args.episodes)
        return -returns.mean(axis=1)

    options = {"seed": args.seed, "popsize": args.popsize, "verbose": -9}
    es = cma.CMAEvolutionStrategy(np.zeros(task.dim), 0.3, options)
    start = time.perf_counter()
    for generation in range(args.generations):
        candidates = np.asarray(es.ask())
        es.tell(list(candidates), costs(candidates).tolist())
        if generation % 5 == 0 or generation == args.generations - 1:
            print(f"generation {generation + 1:>3}: best mean cost {es.result.fbest:.2f}")
    tuned = task.initial + np.asarray(es.result.xbest) * scale
    before = task.heldout(task.initial)
    after = task.heldout(tuned)
    print(f"{args.generations} generations in {time.perf_counter() - start:.1f} s")
    print(f"held-out objective: weak baseline {before['objective']:.2f}, ", end="")
    print(f"tuned {after['objective']:.2f}")
    print(
        "tuned parameters:", dict(zip(task.param_names, np.round(tuned, 4).tolist(), strict=True))
    )


if __name__ == "__main__":
    main()
