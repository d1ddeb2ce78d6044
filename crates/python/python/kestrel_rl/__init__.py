"""kestrel_rl: kestrel's rapier robot simulations, policy-search tasks and searches from Python.

- Gymnasium environments, registered on import: ``kestrel/HelicopterHover-v0`` and
  ``kestrel/QuadrupedWalk-v0`` (:mod:`kestrel_rl.envs`).
- The tasks, for any Python optimiser: :class:`HoverTask` and :class:`GaitTask`, built from a
  config (``HoverTask.from_config("configs/hover.toml")``), evaluate batches of parameters
  in Rust on all cores with the GIL released (``evaluate``) and score parameters on held-out
  scenarios exactly as ``kestrel eval`` does (``heldout``).
- The searches: :func:`search` runs what ``kestrel hover`` / ``kestrel gait`` runs.
- Ray: :class:`kestrel_rl.ray.RayEvaluator` runs a search's batches on a Ray cluster.

Bad arguments raise ``ValueError`` (a wrong dtype: ``TypeError``) with kestrel's message.
"""

from . import envs
from ._native import (
    WEAK_BASELINE,
    GaitTask,
    HoverController,
    HoverTask,
    __version__,
    default_threads,
)
from ._registration import register_envs
from ._search import search

__all__ = [
    "WEAK_BASELINE",
    "envs",
    "GaitTask",
    "HoverController",
    "HoverTask",
    "__version__",
    "default_threads",
    "register_envs",
    "search",
]

register_envs()
