"""The sim-to-sim check: gaits replayed in MuJoCo walk as they walk in kestrel.

Figures measured with `python crates/python/examples/mujoco_replay.py` on configs/gait.toml
(dt 0.005 s, kestrel with 1 solver iteration, flat ground), MuJoCo 4.1, over walks of 2, 4
and 8 s at friction 0.7, 0.85 and 1.0:

| gait    | kestrel m/s | MuJoCo / kestrel speed | saturation kestrel, MuJoCo | height ratio |
|---------|-------------|------------------------|----------------------------|--------------|
| default | 0.125-0.128 | 0.999-1.029            | 6.1-6.4%, 1.7%             | 0.997-1.000  |
| learned | 0.474-0.518 | 0.906-0.967            | 45.1-45.6%, 42.4-42.6%     | 0.995-1.000  |

Those figures are from the servo model and gaits of that time (kp 12, kd 0.1, one PGS sweep,
no velocity reference or target speed limit). With today's (derived gains, the velocity
reference, targets held to half the no-load speed) the 8 s walks at friction 0.85 give: the
default gait 0.0977 m/s in kestrel, MuJoCo/kestrel 0.983, saturation 5.4% and 3.7%; the
default config's seed-1 gait (LEARNED_GAIT below) 0.5575 m/s, 0.916, 10.1% and 8.0%
(docs/src/gait.md). The tolerances leave a margin around those; the speed bar for the learned
gait is at least 85% of kestrel's speed.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import kestrel_rl
import numpy as np
import pytest

pytest.importorskip("mujoco")

from kestrel_rl import mujoco as replay  # noqa: E402  (needs mujoco, checked above)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "mujoco_replay.py"

#: The gait `kestrel gait --config configs/gait.toml` learns (seed 1;
#: tests/library/quadruped_fidelity.rs's LEARNED_GAIT): quick steps with every joint target at
#: the servos' speed limit much of the time, it stresses the contacts and the servo model.
LEARNED_GAIT = np.array(
    [
        0.017943, 0.016447, -0.010698, 0.010224, -0.028431, 0.009318,
        0.058713, -0.043140, 0.115109, 0.094586, 0.160045, 0.628177,
    ]
)  # fmt: skip

#: Walk length: 4 s shows the speed to within 2% of an 8 s walk (table above) at half the cost.
WALK_S = 4.0

#: The standing heights agree to 0.5% (the contacts' penetration differs by under a
#: millimetre); 2% would be 2 mm.
HEIGHT_TOLERANCE = 0.02

#: The default gait: within 3% either way in every measured setting; 10% allows for
#: versions of either engine.
DEFAULT_SPEED_RATIO = (0.9, 1.1)

#: The learned gait is about 8% slower in MuJoCo: more than the default gait, because its
#: quick steps leave more of the motion to the contacts, where the engines differ most.
LEARNED_SPEED_RATIO = (0.85, 1.1)


@pytest.fixture(scope="module")
def task(gait_toml):
    return kestrel_rl.GaitTask.from_config(gait_toml)


@pytest.fixture(scope="module")
def comparisons(task):
    """Both gaits in both engines, once for the module."""
    return {
        "default": replay.compare(task, task.initial, seconds=WALK_S),
        "learned": replay.compare(task, LEARNED_GAIT, seconds=WALK_S),
    }


def test_the_targets_replayed_in_kestrel_are_the_gaits_own_episode(gait_toml):
    # The exposed trajectory is what an episode sends: played back, it walks exactly as far
    # as the task's own episode on the same (fixed) friction. The search's episodes are made
    # as long as the held-out ones, and its penalties are off, so that its return is speed.
    overrides = {
        "env.friction": [0.85, 0.85],
        "env.episode_s": 2.0,
        "objective.search_episode_s": 2.0,
        "objective.saturation_penalty_m_s": 0.0,
        "objective.slip_penalty": 0.0,
    }
    task = kestrel_rl.GaitTask.from_config(gait_toml, overrides=overrides)
    for params in (task.initial, LEARNED_GAIT):
        targets = task.gait_targets(params)
        assert targets.shape == (200, 12) and targets.dtype == np.float32
        np.testing.assert_array_equal(targets[0], task.starting_posture(params))
        played = task.play(targets)
        episode_return = task.evaluate(np.atleast_2d(params), np.array([7], dtype=np.uint64))[0]
        assert played["metrics"]["distance_m"] / 2.0 == pytest.approx(episode_return, rel=1e-6)
        assert played["hip_position_m"].shape == (201, 3)


def test_the_setup_is_the_urdfs_own(task):
    # MuJoCo reads the URDF as written: kestrel's loader must have changed nothing in it.
    setup = task.replay_setup()
    assert setup["warnings"] == []
    assert [s["joint"] for s in setup["servos"][:3]] == ["fl_rotator", "fl_abductor", "fl_knee"]
    model = replay.build_model(setup, friction=0.85)
    assert model.nv == 6 + 12 and model.nu == 0
    assert model.body_subtreemass[0] == pytest.approx(1.51)
    # Standing, the robot touches the floor with its four feet and nothing else, as in
    # kestrel's contact model (foot spheres; leg segments collide with nothing).
    robot = replay.MujocoQuadruped(setup, model)
    robot.reset(task.starting_posture(task.initial))
    for _ in range(50):
        robot.control_step(task.starting_posture(task.initial))
    touching = {int(g) for c in robot.data.contact[: robot.data.ncon] for g in c.geom}
    assert touching == {*robot.feet, model.geom("floor").id}
    assert robot.data.ncon == 4


def test_the_servo_model_is_kestrels():
    servo = {"effort_nm": 1.2, "velocity_rad_s": 6.0, "kp": 12.0, "kd": 0.1, "limits_rad": [-1, 1]}
    setup = {"servos": [servo] * 4, "servo_line": True, "velocity_feedforward": True}
    model = replay.ServoModel({**setup, "control_dt": 0.01})
    still = np.zeros(4)
    # Driving along the motion at half the no-load speed: half the effort is available.
    # Braking against it: the full effort. Within the effort: the PD torque itself. A NaN
    # target holds the joint where it is.
    targets = np.array([0.5, -0.5, 0.05, np.nan])
    torque, saturated = model.torques(targets, still, np.zeros(4), np.array([3.0, 3.0, 0.0, 0.0]))
    np.testing.assert_allclose(torque, [0.6, -1.2, 0.6, 0.0])
    assert saturated == 2
    # Targets beyond the limits are clamped into them first: 12 x (1 - 0.1) = 10.8 N m asked.
    targets = np.array([5.0, -5.0, 0.0, 0.0])
    torque, saturated = model.torques(targets, still, np.array([0.1, 0.1, 0.5, -0.5]), still)
    np.testing.assert_allclose(torque, [1.2, -1.2, -1.2, 1.2])
    assert saturated == 4


def test_the_servo_tracks_the_targets_rate():
    servo = {"effort_nm": 1.2, "velocity_rad_s": 6.0, "kp": 12.0, "kd": 0.1, "limits_rad": [-1, 1]}
    setup = {"servos": [servo] * 3, "servo_line": True, "control_dt": 0.01}
    model = replay.ServoModel({**setup, "velocity_feedforward": True})
    # The first control step has no reference; then the clamped targets' rate, and zero
    # where a target is not finite.
    np.testing.assert_allclose(model.reference(np.array([0.0, 0.9, 0.0])), 0.0)
    # (the second is clamped into its limits, 0.9 to 1.0, and its 10 rad/s capped at 6)
    np.testing.assert_allclose(model.reference(np.array([0.02, 1.5, np.nan])), [2.0, 6.0, 0.0])
    # A joint on its moving target at the target's speed needs no torque.
    torque, saturated = model.torques(np.array([0.02, 1.0, 0.0]), np.array([2.0, 0.0, 0.0]),
                                      np.array([0.02, 1.0, 0.0]), np.array([2.0, 0.0, 0.0]))
    np.testing.assert_allclose(torque, 0.0)
    assert saturated == 0
    model.reset()
    np.testing.assert_allclose(model.reference(np.array([0.5, 0.5, 0.5])), 0.0)
    position_only = replay.ServoModel({**setup, "velocity_feedforward": False})
    position_only.reference(np.zeros(3))
    np.testing.assert_allclose(position_only.reference(np.ones(3)), 0.0)


@pytest.mark.parametrize("gait", ["default", "learned"])
def test_both_engines_stand_at_the_same_height(comparisons, gait):
    c = comparisons[gait]
    assert 0.10 < c.kestrel_standing_height_m < 0.13, c
    assert c.height_ratio == pytest.approx(1.0, abs=HEIGHT_TOLERANCE), c


@pytest.mark.parametrize(
    ("gait", "bounds"), [("default", DEFAULT_SPEED_RATIO), ("learned", LEARNED_SPEED_RATIO)]
)
def test_both_engines_walk_without_falling_at_similar_speeds(comparisons, gait, bounds):
    c = comparisons[gait]
    assert not c.kestrel.fell and not c.mujoco.fell, c
    assert c.kestrel.steps == c.mujoco.steps == 400  # WALK_S at 100 Hz
    assert c.kestrel.speed_m_s > (0.07 if gait == "default" else 0.4), c
    low, high = bounds
    assert low <= c.speed_ratio <= high, c


def test_saturation_is_counted_alike(comparisons):
    # Both gaits' targets move at most half the servos' no-load speed, so in both engines the
    # servos have the torque asked of them most of the time; the engines agree to within a
    # few points (rapier's softer tracking makes kestrel's figure the higher one).
    for c in comparisons.values():
        assert c.mujoco.saturation < 0.15 and c.kestrel.saturation < 0.15, c
        assert abs(c.mujoco.saturation - c.kestrel.saturation) < 0.04, c


def test_the_command_line_reports_both_engines(task, gait_toml, tmp_path):
    params = tmp_path / "params.toml"
    lines = [f"{n} = {float(v)!r}" for n, v in zip(task.param_names, LEARNED_GAIT, strict=True)]
    params.write_text('task = "gait"\n\n[params]\n' + "\n".join(lines) + "\n")
    args = ["--config", str(gait_toml), "--params", str(params), "--seconds", "1"]
    done = subprocess.run(
        [sys.executable, str(EXAMPLE), *args, "--json"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["kestrel"]["steps"] == report["mujoco"]["steps"] == 100
    assert report["speed_ratio"] == report["mujoco"]["speed_m_s"] / report["kestrel"]["speed_m_s"]
    text = subprocess.run(
        [sys.executable, str(EXAMPLE), *args], capture_output=True, text=True, check=True
    ).stdout
    assert "speed (m/s)" in text and "sim-to-sim check" in text
