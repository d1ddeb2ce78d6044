"""`kestrel_rl.search`: what `kestrel hover` writes, from Python."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import kestrel_rl
import pytest

THREE = {"search.iterations": 3}
#: What differs between two runs of the same config: time, and the thread count.
UNTIMED = {"search_seconds", "wall_seconds", "threads", "threads_per_rank"}


def untimed(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in UNTIMED}


@pytest.fixture(scope="module")
def local_summary(hover_toml):
    return kestrel_rl.search(hover_toml, overrides=THREE, threads=2)


def test_search_gives_the_clis_run(local_summary, hover_toml, kestrel_cli, tmp_path):
    out = tmp_path / "cli"
    kestrel_cli(
        "hover",
        "--config",
        str(hover_toml),
        "--set",
        "search.iterations=3",
        "--out",
        str(out),
        "--quiet",
    )
    cli = json.loads((out / "summary.json").read_text())
    assert local_summary["final"]["params"] == cli["final"]["params"]
    assert untimed(local_summary) == untimed(cli)


def test_search_writes_the_run_directory_and_refuses_to_overwrite_it(
    hover_toml, local_summary, tmp_path
):
    out = tmp_path / "run"
    summary = kestrel_rl.search(hover_toml, out=out, overrides=THREE, threads=1)
    assert untimed(summary) == untimed(local_summary) and summary["threads"] == 1
    for name in ("summary.json", "params.toml", "history.csv", "config.toml", "trajectory.csv"):
        assert (out / name).is_file(), name
    with pytest.raises(ValueError, match="--force"):
        kestrel_rl.search(hover_toml, out=out, overrides=THREE)
    assert kestrel_rl.search(hover_toml, out=out, overrides=THREE, force=True)["iterations"] == 3


def test_a_gait_search_runs_from_its_config(gait_toml):
    summary = kestrel_rl.search(
        gait_toml,
        overrides={
            "search.iterations": 1,
            "search.perturbations": 2,
            "env.episode_s": 0.5,
            "eval.episodes": 2,
            "eval.robustness_episodes": 0,
        },
    )
    assert summary["task"] == "gait" and summary["iterations"] == 1
    assert set(summary["final"]["params"]) == set(
        kestrel_rl.GaitTask.from_config(gait_toml).param_names
    )


def test_bad_input_is_a_value_error_and_leaves_no_run(hover_toml, tmp_path):
    out = tmp_path / "never"
    with pytest.raises(ValueError, match="search.iterations"):
        kestrel_rl.search(hover_toml, out=out, overrides={"search.iterations": 0})
    with pytest.raises(ValueError, match="unknown field `episodez`"):
        kestrel_rl.search(hover_toml, out=out, overrides={"eval.episodez": 3})
    with pytest.raises(ValueError, match="not a dotted config key"):
        kestrel_rl.search(hover_toml, out=out, overrides={"search..seed": 3})
    assert not out.exists()
    with pytest.raises(ValueError, match="no checkpoint|not the directory"):
        kestrel_rl.search(None, resume=tmp_path)


class Failing:
    """An evaluator whose batches fail after the first: the search stops, raising it."""

    def __init__(self):
        self.calls = 0

    def _bind(self, task_name, config_toml):
        self.task = kestrel_rl.HoverTask.from_toml(config_toml)
        self.threads = 1
        return self

    def rollouts(self, index, points, job_points, job_seeds):
        self.calls += 1
        if self.calls > 1:
            raise ConnectionError("the cluster went away")
        return self.task._rollouts(index, points, job_points, job_seeds, 1)


def test_an_evaluator_that_fails_stops_the_search_with_its_exception_and_a_resumable_run(
    hover_toml, local_summary, tmp_path
):
    out = tmp_path / "run"
    with pytest.raises(ConnectionError, match="went away"):
        kestrel_rl.search(hover_toml, out=out, overrides=THREE, evaluator=Failing(), quiet=False)
    assert (out / "checkpoint.toml").is_file() and not (out / "summary.json").exists()
    resumed = kestrel_rl.search(None, resume=out)
    assert resumed["final"]["params"] == local_summary["final"]["params"]


def test_ctrl_c_stops_the_search_resumably_and_python_gets_the_signal_back(hover_toml, tmp_path):
    out = tmp_path / "run"
    short = {"env.episode_steps": 50}

    def ctrl_c_once_under_way() -> None:
        # Once the first iteration's checkpoint is written, not at a fixed delay that a loaded
        # machine may spend still setting up.
        deadline = time.monotonic() + 60
        while not (out / "checkpoint.toml").is_file() and time.monotonic() < deadline:
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=ctrl_c_once_under_way, daemon=True).start()
    # 2000 iterations (about a minute here): a lost Ctrl-C fails the test instead of hanging it.
    with pytest.raises(KeyboardInterrupt, match="--resume"):
        kestrel_rl.search(hover_toml, out=out, overrides={**short, "search.iterations": 2000})
    assert (out / "checkpoint.toml").is_file() and not (out / "summary.json").exists()
    # Python's own handler is back, and kestrel's "a second Ctrl-C exits" is not armed.
    for _ in range(2):
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
    # A later search in the same process is not stopped by those signals.
    summary = kestrel_rl.search(hover_toml, overrides={**short, "search.iterations": 2})
    assert summary["iterations"] == 2
