"""``normalize_actions=True``: actions in [-1, 1] mapped affinely onto the physical limits.

Component ``i`` of a normalised action ``u`` drives the env with
``mid[i] + half[i] * u[i]``, where ``mid`` and ``half`` are the middle and half-width of
the physical action space: -1 is the lower limit, 1 the upper, 0 the middle of the range.
Values beyond [-1, 1] map beyond the limits, where the env clamps them as it clamps any
physical action (the quadruped's servos to the joint limits, the hover's controls to
[-1, 1]). The hover's physical space is [-1, 1] already, so its actions pass unchanged.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces


class ActionScale:
    """The affine map from a normalised action space onto a physical one."""

    def __init__(self, physical: spaces.Box, batched: bool = False) -> None:
        #: Whether actions come a batch at a time (a vector env's ``[N, n]``), else one
        #: ``[n]`` at a time.
        self.batched = batched
        low = physical.low.astype(np.float64)
        high = physical.high.astype(np.float64)
        dtype = physical.dtype
        self.mid = ((low + high) / 2).astype(dtype)
        self.half = ((high - low) / 2).astype(dtype)
        self.space = spaces.Box(-1.0, 1.0, shape=physical.shape, dtype=dtype)

    def physical(self, action: Any) -> np.ndarray:
        """The physical action a normalised action (or a batch of them, one per row, when
        ``batched``) stands for; ``ValueError`` for one of another shape (it would broadcast
        against the limits, or fail with numpy's words instead of the env's)."""
        u = np.asarray(action, dtype=self.space.dtype)
        (n,) = self.space.shape
        if self.batched and (u.ndim != 2 or u.shape[1] != n):
            raise ValueError(f"actions must have shape [N, {n}] (got {list(u.shape)})")
        if not self.batched and u.shape != (n,):
            raise ValueError(f"action must have shape [{n}] (got {list(u.shape)})")
        return self.mid + self.half * u
