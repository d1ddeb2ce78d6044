"""The examples run (briefly)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(script: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_cma_tunes_the_hover_controller():
    pytest.importorskip("cma")
    out = run("cma_hover.py", "--generations", "3", "--episodes", "2", "--popsize", "6")
    assert "held-out objective: weak baseline -100.22" in out


def test_lbfgs_tunes_the_hover_on_the_exact_gradient():
    pytest.importorskip("scipy")
    out = run("lbfgs_hover.py", "--iterations", "3", "--episodes", "2")
    assert "held-out objective: weak baseline -100.22" in out
    tuned = float(out.split("tuned ")[1].split()[0])
    assert tuned > -100.22, out


def test_the_benchmark_reports_both_rates_and_their_ratio():
    report = json.loads(run("bench_quadruped.py", "--steps", "100", "--rounds", "1"))
    assert report["rust_steps_per_s"] > 0 and report["python_steps_per_s"] > 0
    assert 0 < report["ratio"] < 2


def test_the_render_benchmark_reports_frame_and_step_rates():
    report = json.loads(run("bench_render.py", "--steps", "40", "--frames", "3", "--rounds", "1", "--size", "64"))
    for figures in report.values():
        assert figures["render_fps"] > 0 and figures["steps_per_s_no_render_mode"] > 0
        assert figures["steps_per_s_rendering_every_step"] > 0
        assert 0 < figures["not_rendering_ratio"] < 3
