"""Tune the hover controller with SciPy's L-BFGS-B on kestrel's exact gradient.

`HoverTask.gradient(params, seeds)` flies each scenario once in forward-mode dual numbers
and returns every scenario's return and its exact gradient (the lecture's analytical,
RTRL row; `search.method = "analytic"` in a config). With the scenarios fixed (PEGASUS) the
objective is a deterministic function of the parameters, which is what a quasi-Newton
method needs. The result is scored on held-out scenarios as `kestrel eval` would.

    pip install scipy
    python crates/python/examples/lbfgs_hover.py [--iterations 40] [--episodes 8]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import kestrel_rl
import numpy as np
from scipy.optimize import minimize

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "hover.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=40, help="L-BFGS-B iterations")
    parser.add_argument("--episodes", type=int, default=8, help="fixed scenarios")
    parser.add_argument("--bound", type=float, default=3.0, help="box, in parameter scales")
    args = parser.parse_args()

    task = kestrel_rl.HoverTask.from_config(CONFIG)
    scenarios = np.arange(args.episodes, dtype=np.uint64)  # fixed: the same every call
    scale = task.scales

    def cost_and_gradient(x: np.ndarray) -> tuple[float, np.ndarray]:
        """Mean cost over the scenarios and its gradient, in units of the parameter scales."""
        returns, gradients = task.gradient(task.initial + x * scale, scenarios)
        return -float(returns.mean()), -gradients.mean(axis=0) * scale

    start = time.perf_counter()
    result = minimize(
        cost_and_gradient,
        np.zeros(task.dim),
        jac=True,
        method="L-BFGS-B",
        bounds=[(-args.bound, args.bound)] * task.dim,
        options={"maxiter": args.iterations},
    )
    tuned = task.initial + result.x * scale
    before = task.heldout(task.initial)
    after = task.heldout(tuned)
    seconds = time.perf_counter() - start
    print(f"L-BFGS-B: {result.nit} iterations, {result.nfev} gradients in {seconds:.1f} s")
    print(f"held-out objective: weak baseline {before['objective']:.2f}, ", end="")
    print(f"tuned {after['objective']:.2f}")
    print(f"held-out cost ratio {after['objective'] / before['objective']:.3f}")
    print(f"crashes {after['crashes']}")


if __name__ == "__main__":
    main()
