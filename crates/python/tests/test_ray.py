"""The Ray evaluator on a local 2-CPU Ray: the same searches as the local pool."""

from __future__ import annotations

import kestrel_rl
import pytest

pytest.importorskip("ray")

import ray  # noqa: E402
from kestrel_rl.ray import RayEvaluator, WorkerFailed  # noqa: E402

THREE = {"search.iterations": 3}


def test_a_search_on_ray_gives_the_local_searchs_params(hover_toml, ray_cluster):
    local = kestrel_rl.search(hover_toml, overrides=THREE, threads=2)
    with RayEvaluator() as evaluator:  # the cluster ray.init connected to: 2 actors
        on_ray = kestrel_rl.search(hover_toml, overrides=THREE, evaluator=evaluator)
        assert len(evaluator._actors) == 2
    assert on_ray["final"]["params"] == local["final"]["params"]
    assert on_ray["eval"] == local["eval"] and on_ray["threads"] == 2


def test_lr_action_explores_on_ray_as_locally(hover_toml, ray_cluster):
    overrides = {
        "search.iterations": 2,
        "search.method": "lr-action",
        "env.episode_steps": 100,
        "eval.episodes": 4,
    }
    local = kestrel_rl.search(hover_toml, overrides=overrides, threads=1)
    with RayEvaluator(num_actors=2, chunks_per_actor=3) as evaluator:
        on_ray = kestrel_rl.search(hover_toml, overrides=overrides, evaluator=evaluator)
    assert on_ray["final"]["params"] == local["final"]["params"]


def test_a_gait_search_with_its_robustness_sweep_on_ray(gait_toml, ray_cluster):
    overrides = {
        "search.iterations": 1,
        "search.perturbations": 2,
        "env.episode_s": 0.3,
        "eval.episodes": 2,
        "eval.robustness_episodes": 1,
    }
    local = kestrel_rl.search(gait_toml, overrides=overrides, threads=2)
    with RayEvaluator(num_actors=1) as evaluator:
        on_ray = kestrel_rl.search(gait_toml, overrides=overrides, evaluator=evaluator)
    assert on_ray["final"]["params"] == local["final"]["params"]
    assert on_ray["eval"] == local["eval"]


class _KillsAnActor(RayEvaluator):
    """Kills its actor 1 before the search's second batch."""

    def _bind(self, task_name, config_toml):
        session = super()._bind(task_name, config_toml)
        rollouts, calls = session.rollouts, []

        def killing(*args):
            calls.append(1)
            if len(calls) == 2:
                ray.kill(self._actors[1], no_restart=True)
            return rollouts(*args)

        session.rollouts = killing
        return session


def test_a_killed_ray_worker_ends_the_search_with_an_exception_naming_it(
    hover_toml, ray_cluster, tmp_path
):
    out = tmp_path / "run"
    local = kestrel_rl.search(hover_toml, overrides=THREE, threads=2)
    with _KillsAnActor(num_actors=2) as evaluator:
        with pytest.raises(WorkerFailed, match="Ray actor 1 of 2") as failed:
            kestrel_rl.search(hover_toml, out=out, overrides=THREE, evaluator=evaluator)
    assert failed.value.actor == 1 and failed.value.actors == 2
    # Nothing already written is lost: the run resumes to the uninterrupted run's end.
    assert (out / "checkpoint.toml").is_file() and not (out / "summary.json").exists()
    resumed = kestrel_rl.search(None, resume=out)
    assert resumed["final"]["params"] == local["final"]["params"]
