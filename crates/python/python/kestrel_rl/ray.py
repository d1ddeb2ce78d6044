"""Ray: a search's batches run on the actors of a Ray cluster.

Each actor holds the task, built once from the resolved config text the search gives it
(files the config names, such as a URDF, must exist at the same path on every node). A
batch is split into contiguous chunks of jobs, handed to idle actors as they finish, and
the results are returned in job order; the Rust search reduces them in that order, so a
search on the cluster gives exactly the parameters a local one does::

    import ray, kestrel_rl
    from kestrel_rl.ray import RayEvaluator

    ray.init()                              # or ray.init(address="auto") on a cluster
    summary = kestrel_rl.search("configs/hover.toml", evaluator=RayEvaluator())
"""

from __future__ import annotations

from typing import Any

import numpy as np
import ray

__all__ = ["RayEvaluator", "WorkerFailed"]


class WorkerFailed(RuntimeError):
    """A Ray actor died during a batch (its node went away, it was killed, it ran out of
    memory). The search stops with this exception; its run directory keeps the checkpoint
    of the last completed iteration, so ``search(None, resume=out)`` continues it.

    Attributes:
        actor: the actor's place among the evaluator's actors (0-based).
        actors: how many actors the evaluator had.
        actor_id: Ray's id of the actor.
    """

    def __init__(self, actor: int, actors: int, actor_id: str, cause: BaseException) -> None:
        super().__init__(
            f"Ray actor {actor} of {actors} (actor id {actor_id}) failed during a batch: "
            f"{type(cause).__name__}: {cause}"
        )
        self.actor = actor
        self.actors = actors
        self.actor_id = actor_id


def _task_class(name: str) -> Any:
    import kestrel_rl

    return {"hover": kestrel_rl.HoverTask, "gait": kestrel_rl.GaitTask}[name]


@ray.remote
class _TaskActor:
    """One worker: a task built from its resolved config, running batches on ``threads``
    rayon workers of its own (never the machine's core count, which Ray shares out)."""

    def __init__(self, task_name: str, config_toml: str, threads: int) -> None:
        self._task = _task_class(task_name).from_toml(config_toml)
        self._threads = threads

    def rollouts(
        self, index: int, points: np.ndarray, job_points: np.ndarray, job_seeds: np.ndarray
    ) -> tuple[np.ndarray, ...]:
        return self._task._rollouts(index, points, job_points, job_seeds, self._threads)

    def explore(
        self,
        index: int,
        params: np.ndarray,
        scenario_seeds: np.ndarray,
        exploration_seeds: np.ndarray,
        sigma: float,
    ) -> list[tuple[np.ndarray, np.ndarray, int]]:
        return self._task._explore(
            index, params, scenario_seeds, exploration_seeds, sigma, self._threads
        )


def _chunks(n: int, parts: int) -> list[slice]:
    """``parts`` contiguous slices covering ``range(n)`` (fewer if ``n`` is small)."""
    parts = max(1, min(parts, n))
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]


class _Session:
    """The evaluator bound to one task: what the Rust search calls for each batch."""

    def __init__(self, actors: list[Any], threads: int, chunks_per_actor: int) -> None:
        self._actors = actors
        self.threads = threads * len(actors)
        self._parts = chunks_per_actor * len(actors)

    def rollouts(
        self, index: int, points: np.ndarray, job_points: np.ndarray, job_seeds: np.ndarray
    ) -> tuple[np.ndarray, ...]:
        """The batch's rollouts in job order: ``(returns, status, steps, metrics)``."""
        points_ref = ray.put(points)
        results = self._run(
            lambda actor, c: actor.rollouts.remote(index, points_ref, job_points[c], job_seeds[c]),
            _chunks(len(job_points), self._parts),
        )
        if not results:
            return _empty_batch()
        return tuple(np.concatenate([r[k] for r in results]) for k in range(4))

    def explore(
        self,
        index: int,
        params: np.ndarray,
        scenario_seeds: np.ndarray,
        exploration_seeds: np.ndarray,
        sigma: float,
    ) -> list[tuple[np.ndarray, np.ndarray, int]]:
        """The exploring rollouts (lr-action) in job order."""
        results = self._run(
            lambda actor, c: actor.explore.remote(
                index, params, scenario_seeds[c], exploration_seeds[c], sigma
            ),
            _chunks(len(scenario_seeds), self._parts),
        )
        return [item for chunk in results for item in chunk]


    def _run(self, submit: Any, chunks: list[slice]) -> list[Any]:
        """Each chunk's result, in chunk order: chunks go to idle actors as they finish (an
        actor that finishes early takes more). An actor that dies ends the batch with
        :class:`WorkerFailed` naming it."""
        results: list[Any] = [None] * len(chunks)
        todo = list(reversed(range(len(chunks))))
        idle = list(reversed(range(len(self._actors))))
        pending: dict[Any, tuple[int, int]] = {}
        while todo or pending:
            while todo and idle:
                actor, chunk = idle.pop(), todo.pop()
                pending[submit(self._actors[actor], chunks[chunk])] = (chunk, actor)
            [done], _ = ray.wait(list(pending), num_returns=1)
            chunk, actor = pending.pop(done)
            try:
                results[chunk] = ray.get(done)
            except ray.exceptions.RayActorError as e:
                actor_id = self._actors[actor]._actor_id.hex()
                raise WorkerFailed(actor, len(self._actors), actor_id, e) from e
            idle.append(actor)
        return results


def _empty_batch() -> tuple[np.ndarray, ...]:
    from kestrel_rl._native import ROLLOUT_METRICS

    return (
        np.zeros(0, np.float64),
        np.zeros(0, np.uint8),
        np.zeros(0, np.uint64),
        np.zeros((0, ROLLOUT_METRICS), np.float64),
    )


class RayEvaluator:
    """Runs a search's batches on Ray actors: pass it as ``search(..., evaluator=...)``.

    Args:
        num_actors: how many actors; default: as many as the cluster has CPUs free for
            ``cpus_per_actor`` each (at least one).
        cpus_per_actor: CPUs Ray reserves for each actor, and the rayon threads it runs
            rollouts on (explicit: an actor never sizes its pool by the node's core count).
        chunks_per_actor: how many pieces a batch is cut into per actor, so that actors
            that finish early take more.
        actor_options: further ``ray.remote`` options for the actors (``resources``,
            ``runtime_env``, ``scheduling_strategy``).

    With no arguments it uses the cluster ``ray.init`` connected to (and calls ``ray.init()``
    itself, as Ray does, if nothing did). The actors are started for the first search and
    reused by the next ones of the same config; :meth:`close` stops them.
    """

    def __init__(
        self,
        num_actors: int | None = None,
        *,
        cpus_per_actor: int = 1,
        chunks_per_actor: int = 4,
        actor_options: dict[str, Any] | None = None,
    ) -> None:
        if num_actors is not None and num_actors < 1:
            raise ValueError(f"num_actors must be at least 1 (got {num_actors})")
        if cpus_per_actor < 1 or chunks_per_actor < 1:
            raise ValueError("cpus_per_actor and chunks_per_actor must be at least 1")
        self.num_actors = num_actors
        self.cpus_per_actor = cpus_per_actor
        self.chunks_per_actor = chunks_per_actor
        self.actor_options = dict(actor_options or {})
        self._actors: list[Any] = []
        self._bound_to: tuple[str, str] | None = None

    def _count(self) -> int:
        if self.num_actors is not None:
            return self.num_actors
        free = ray.available_resources().get("CPU", 0.0)
        return max(1, int(free // self.cpus_per_actor))

    def _bind(self, task_name: str, config_toml: str) -> _Session:
        """Called by the search once its task is built: actors holding the same task."""
        if not ray.is_initialized():
            ray.init()
        if self._bound_to != (task_name, config_toml):
            self.close()
            options = {"num_cpus": self.cpus_per_actor, **self.actor_options}
            self._actors = [
                _TaskActor.options(**options).remote(task_name, config_toml, self.cpus_per_actor)
                for _ in range(self._count())
            ]
            self._bound_to = (task_name, config_toml)
        return _Session(self._actors, self.cpus_per_actor, self.chunks_per_actor)

    def close(self) -> None:
        """Stop the actors (a later search starts new ones)."""
        for actor in self._actors:
            ray.kill(actor)
        self._actors = []
        self._bound_to = None

    def __enter__(self) -> RayEvaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
