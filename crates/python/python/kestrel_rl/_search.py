"""``search()``: the CLI's searches from Python."""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

from . import _native


def search(
    config: str | PathLike[str] | None,
    out: str | PathLike[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    threads: int | None = None,
    *,
    evaluator: Any = None,
    force: bool = False,
    quiet: bool = True,
    resume: str | PathLike[str] | None = None,
) -> dict[str, Any]:
    """Run the search of a hover or gait config and return its ``summary.json`` as a dict.

    This is ``kestrel hover`` / ``kestrel gait``: the same run directory, the same
    parameters for the same config (``{"search.iterations": 3}`` is
    ``--set search.iterations=3``), on ``threads`` workers (default: one per core; results
    do not depend on it).

    Args:
        config: the config file (its ``task`` says hover or gait).
        out: the run directory to write. ``None``: a temporary one, removed after
            ``summary.json`` is read.
        overrides: config keys by dotted path.
        threads: worker threads of the local evaluator.
        evaluator: run the batches elsewhere, e.g. ``kestrel_rl.ray.RayEvaluator()``.
        force: overwrite a completed or unfinished run in ``out``.
        quiet: print nothing (else the CLI's progress lines, on stderr).
        resume: continue the unfinished run in this directory (``config`` may be ``None``).

    Raises:
        ValueError: bad input (config key, value, URDF, run directory), with kestrel's message.
        KeyboardInterrupt: Ctrl-C (or any signal whose Python handler raises) stopped the
            run after its iteration in flight and checkpoint; ``search(None, resume=out)``
            continues it.
    """
    scratch = None
    if out is None and resume is None:
        scratch = Path(tempfile.mkdtemp(prefix="kestrel-search-"))
        out = scratch / "run"
    try:
        _native.search(
            config,
            out,
            dict(overrides) if overrides is not None else None,
            threads,
            evaluator,
            force,
            quiet,
            resume,
        )
        run_dir = Path(resume if resume is not None else out)  # type: ignore[arg-type]
        return json.loads((run_dir / "summary.json").read_text())
    finally:
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
