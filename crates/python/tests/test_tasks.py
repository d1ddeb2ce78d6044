"""Batched evaluation of the tasks: exact agreement with `kestrel eval`, shapes, errors."""

from __future__ import annotations

import json
import pickle

import kestrel_rl
import numpy as np
import pytest

#: A short gait: 1 s episodes, 3 held-out ones, no robustness sweep.
#: Short gait episodes, the search's as long as the held-out ones (so that the mean of
#: `evaluate` on held-out seeds is `heldout`'s objective).
SHORT_GAIT = {
    "env.episode_s": 1.0,
    "objective.search_episode_s": 1.0,
    "eval.episodes": 3,
    "eval.robustness_episodes": 0,
}


@pytest.fixture(scope="module")
def hover(hover_toml):
    return kestrel_rl.HoverTask.from_config(hover_toml)


@pytest.fixture(scope="module")
def gait(gait_toml):
    return kestrel_rl.GaitTask.from_config(gait_toml, overrides=SHORT_GAIT)


def params_toml(task, params) -> str:
    lines = [f'task = "{task.name}"', "", "[params]"]
    lines += [f"{n} = {float(v)!r}" for n, v in zip(task.param_names, params, strict=True)]
    return "\n".join(lines) + "\n"


def test_heldout_of_the_weak_baseline_is_kestrel_evals_report(
    hover, hover_toml, kestrel_cli, tmp_path
):
    np.testing.assert_array_equal(hover.initial, kestrel_rl.WEAK_BASELINE)
    path = tmp_path / "weak.toml"
    path.write_text(params_toml(hover, kestrel_rl.WEAK_BASELINE))
    cli = json.loads(
        kestrel_cli("eval", "--config", str(hover_toml), "--params", str(path), "--json")
    )
    assert hover.heldout(kestrel_rl.WEAK_BASELINE) == cli


def test_heldout_of_a_gait_is_kestrel_evals_report(gait, gait_toml, kestrel_cli, tmp_path):
    path = tmp_path / "gait.toml"
    path.write_text(params_toml(gait, gait.initial))
    sets = [a for k, v in SHORT_GAIT.items() for a in ("--set", f"{k}={v}")]
    cli = json.loads(
        kestrel_cli("eval", "--config", str(gait_toml), "--params", str(path), "--json", *sets)
    )
    report = gait.heldout(gait.initial)
    assert report == cli and {"objective", "speed_m_s", "falls"} <= report.keys()


def test_evaluate_returns_each_rows_return_on_its_seed_on_any_thread_count(hover):
    rng = np.random.default_rng(0)
    params = hover.initial + 0.05 * hover.scales * rng.standard_normal((6, 12))
    seeds = np.arange(100, 106, dtype=np.uint64)
    batch = hover.evaluate(params, seeds, threads=2)
    assert batch.dtype == np.float64 and batch.shape == (6,)
    one_by_one = [
        hover.evaluate(p[None, :], s[None], threads=1)[0]
        for p, s in zip(params, seeds, strict=True)
    ]
    np.testing.assert_array_equal(batch, one_by_one)
    # Fortran order and strided views are read by value.
    np.testing.assert_array_equal(hover.evaluate(np.asfortranarray(params), seeds), batch)
    np.testing.assert_array_equal(hover.evaluate(params[::2], seeds[::2]), batch[::2])


def test_the_mean_of_evaluate_on_held_out_seeds_is_heldouts_objective(gait):
    seeds = gait.held_out_seeds(gait.held_out_episodes)
    returns = gait.evaluate(np.tile(gait.initial, (len(seeds), 1)), seeds)
    assert sum(returns.tolist()) / len(seeds) == gait.heldout(gait.initial)["objective"]


def test_overrides_are_applied_and_the_resolved_config_rebuilds_the_task(hover_toml, hover):
    seeded = kestrel_rl.HoverTask.from_config(hover_toml, overrides={"search.seed": 2})
    assert "seed = 2" in seeded.config_toml
    assert not np.array_equal(seeded.held_out_seeds(3), hover.held_out_seeds(3))
    copy = pickle.loads(pickle.dumps(seeded))
    assert type(copy) is kestrel_rl.HoverTask and copy.config_toml == seeded.config_toml
    assert copy.heldout(copy.initial, episodes=2) == seeded.heldout(seeded.initial, episodes=2)


def test_bad_arguments_raise_value_or_type_errors_with_kestrels_text(hover, hover_toml, tmp_path):
    seeds = np.zeros(2, np.uint64)
    with pytest.raises(ValueError, match=r"shape \[N, 12\]"):
        hover.evaluate(np.zeros((2, 11)), seeds)
    with pytest.raises(ValueError, match="seeds has 3 entries but params has 2"):
        hover.evaluate(np.zeros((2, 12)), np.zeros(3, np.uint64))
    with pytest.raises(TypeError, match="float32"):
        hover.evaluate(np.zeros((2, 12), np.float32), seeds)
    with pytest.raises(TypeError, match="int64"):
        hover.evaluate(np.zeros((2, 12)), np.zeros(2, np.int64))
    with pytest.raises(ValueError, match="threads"):
        hover.evaluate(np.zeros((2, 12)), seeds, threads=0)
    with pytest.raises(ValueError, match=r"shape \[12\]"):
        hover.heldout(np.zeros(3))
    with pytest.raises(ValueError, match=r"--set search.iterationz: unknown field"):
        kestrel_rl.HoverTask.from_config(hover_toml, overrides={"search.iterationz": 3})
    with pytest.raises(ValueError, match=r"bad.toml:\d+:\d+: key `search.eps`"):
        bad = tmp_path / "bad.toml"
        bad.write_text(hover_toml.read_text().replace("eps = 0.05", "eps = -1.0"))
        kestrel_rl.HoverTask.from_config(bad)
    with pytest.raises(ValueError, match="robot.urdf"):
        kestrel_rl.GaitTask.from_config(
            hover_toml.parent / "gait.toml", overrides={"robot.urdf": "no.urdf"}
        )
    with pytest.raises(ValueError, match="a gait config was expected"):
        kestrel_rl.GaitTask.from_config(hover_toml)
    with pytest.raises(ValueError, match="config text"):
        kestrel_rl.HoverTask.from_toml("task = 'hover'\n[env]\nsubsteps = 0\n")


def test_hover_gradient_is_the_derivative_of_the_returns_kestrel_flies(hover, hover_toml):
    seeds = np.arange(3, dtype=np.uint64)
    params = hover.initial
    returns, gradients = hover.gradient(params, seeds)
    assert returns.shape == (3,) and gradients.shape == (3, hover.dim)
    # The dual-number episode is the rapier episode, to f32 rounding.
    rapier = hover.evaluate(np.tile(params, (3, 1)), seeds)
    np.testing.assert_allclose(returns, rapier, rtol=1e-5)
    # Central differences of rapier's own rollouts along one direction (eps 1e-2 of each
    # scale: small enough for the truncation error, large against f32 rounding).
    direction = hover.scales * np.linspace(-1.0, 1.0, hover.dim)
    eps = 1e-2
    up = hover.evaluate(np.tile(params + eps * direction, (3, 1)), seeds)
    down = hover.evaluate(np.tile(params - eps * direction, (3, 1)), seeds)
    np.testing.assert_allclose(gradients @ direction, (up - down) / (2 * eps), rtol=3e-2)
    # The pipeline integrator is not the model the gradient differentiates.
    pipeline = kestrel_rl.HoverTask.from_config(
        hover_toml, overrides={"env.integrator": "pipeline"}
    )
    with pytest.raises(ValueError, match="integrator"):
        pipeline.gradient(params, seeds)
