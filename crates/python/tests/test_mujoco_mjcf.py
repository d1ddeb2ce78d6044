"""A gait learned on an MJCF robot replays in MuJoCo on that same file.

The Menagerie's Unitree Go1 (test data: skipped without it or without mujoco). The gait is
the one `kestrel gait --config configs/gait.toml --set robot.mjcf=.../go1.xml` learns
(seed 1: 2.95 m/s held-out in kestrel, 0 falls).
"""

from __future__ import annotations

import kestrel_rl
import numpy as np
import pytest

pytest.importorskip("mujoco")

from kestrel_rl import mujoco as replay  # noqa: E402  (needs mujoco, checked above)

#: configs/gait.toml's seed-1 gait on go1.xml, in GaitTask.param_names order.
GO1_GAIT = np.array(
    [
        0.096407, -0.112096, 0.021104, 0.077978, -0.144163, 0.142932,
        0.313631, 0.189807, 0.278456, 0.215263, 0.273792, 0.357644,
    ]
)  # fmt: skip


@pytest.fixture(scope="module")
def go1_task(gait_toml, test_data):
    go1 = test_data / "mjcf-corpus" / "go1.xml"
    return kestrel_rl.GaitTask.from_config(gait_toml, overrides={"robot.mjcf": str(go1)})


def test_the_setup_is_the_mjcf_files_own(go1_task):
    setup = go1_task.replay_setup()
    assert setup["robot_format"] == "mjcf"
    model = replay.build_model(setup, friction=0.85)
    # The file's free joint is the base; its 12 actuators are there but produce nothing.
    assert model.nv == 6 + 12 and model.nu == 12
    assert model.body_subtreemass[0] == pytest.approx(12.743448, rel=1e-4)
    assert [s["kp"] for s in setup["servos"]] == [100.0] * 12


def test_the_learned_gait_walks_in_mujoco_at_85_percent_of_kestrels_speed(go1_task):
    c = replay.compare(go1_task, GO1_GAIT, seconds=4.0)
    assert not c.kestrel.fell and not c.mujoco.fell, c
    assert c.kestrel.speed_m_s > 1.0, c
    assert c.speed_ratio >= 0.85, c
