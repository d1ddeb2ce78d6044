"""Shared fixtures: the repository's configs, third-party robot files (the test-data
directory), the `kestrel` CLI to compare with, Ray."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
CONFIGS = ROOT / "configs"


@pytest.fixture(scope="session")
def hover_toml() -> Path:
    return CONFIGS / "hover.toml"


@pytest.fixture(scope="session")
def gait_toml() -> Path:
    return CONFIGS / "gait.toml"


@pytest.fixture(scope="session")
def test_data() -> Path:
    """The directory of third-party robot files (`urdf-corpus/`, `mjcf-corpus/`) named by
    KESTREL_TEST_DATA, as the Rust tests find it (crates/test-data): the repository ships only
    files kestrel wrote itself. Skips where the variable is unset; fails instead where
    KESTREL_REQUIRE_TEST_DATA is set too (CI), so that nothing is skipped unnoticed."""
    given = os.environ.get("KESTREL_TEST_DATA")
    if not given:
        if os.environ.get("KESTREL_REQUIRE_TEST_DATA"):
            pytest.fail("KESTREL_REQUIRE_TEST_DATA is set but KESTREL_TEST_DATA is not")
        pytest.skip(
            "needs third-party robot files: set KESTREL_TEST_DATA to the directory holding "
            "urdf-corpus/ and mjcf-corpus/ to run it"
        )
    root = Path(given)
    assert (root / "urdf-corpus").is_dir(), f"KESTREL_TEST_DATA={given} has no urdf-corpus/"
    return root


def _find_kestrel() -> Path | None:
    given = os.environ.get("KESTREL_BIN")
    if given:
        return Path(given)
    for profile in ("release", "debug"):
        candidate = ROOT / "target" / profile / "kestrel"
        if candidate.is_file():
            return candidate
    found = shutil.which("kestrel")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def kestrel_cli():
    """Runs the `kestrel` binary (KESTREL_BIN, else the workspace's target/): what the
    package must agree with. Skips where it has not been built."""
    binary = _find_kestrel()
    if binary is None or not binary.is_file():
        pytest.skip("no kestrel binary: build it with `cargo build --release` or set KESTREL_BIN")

    def run(*args: str) -> str:
        done = subprocess.run(
            [str(binary), *args], cwd=ROOT, capture_output=True, text=True, timeout=600
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.fixture(scope="session")
def ray_cluster():
    """A local Ray with 2 CPUs, for the whole session."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        yield ray
    finally:
        ray.shutdown()
