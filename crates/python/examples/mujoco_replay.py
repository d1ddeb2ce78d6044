"""Replays a gait in MuJoCo and in kestrel, and prints both engines' speed, falls, saturation.

A sim-to-sim check: a gait that only walks in rapier exploits the simulator. Both
engines walk the same joint-target trajectory (kestrel's open-loop gait controller) through
the same servo model, gains, damping, armature, friction and time step, on flat ground
(``kestrel_rl.mujoco`` says what is shared and what differs). Without ``--params`` it
replays the config's initial gait (the robot's default gait unless ``[initial]`` says
otherwise).

    python crates/python/examples/mujoco_replay.py --config configs/gait.toml \\
        [--params runs/gait-.../params.toml] [--seconds 8] [--friction 0.85] \\
        [--set env.dt=0.0025 ...] [--json]

Needs ``pip install mujoco``.
"""

from __future__ import annotations

import argparse
import json
import tomllib
from typing import Any

import kestrel_rl
from kestrel_rl import mujoco as replay

#: Issue 15's bar: MuJoCo walks at least this fraction of kestrel's speed, without a fall.
REQUIRED_SPEED_RATIO = 0.85


def parse_set(item: str) -> tuple[str, Any]:
    """``KEY=VALUE`` (the CLI's ``--set``), the value read as TOML, else as a string."""
    key, sep, value = item.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"--set {item!r}: expected KEY=VALUE")
    try:
        return key, tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        return key, value


def table(c: replay.Comparison) -> str:
    """Both engines side by side."""
    k, m = c.kestrel, c.mujoco

    def row(label: str, a: str, b: str) -> str:
        return f"{label:<22}{a:>12}{b:>12}"

    fell = {False: "no", True: "FELL"}
    lines = [
        row("", "kestrel", "mujoco"),
        row("speed (m/s)", f"{k.speed_m_s:.4f}", f"{m.speed_m_s:.4f}"),
        row("distance (m)", f"{k.distance_m:.3f}", f"{m.distance_m:.3f}"),
        row("fell", fell[k.fell], fell[m.fell]),
        row("servo saturation", f"{k.saturation:.1%}", f"{m.saturation:.1%}"),
        row("largest tilt (deg)", f"{k.max_tilt_deg:.1f}", f"{m.max_tilt_deg:.1f}"),
        row(
            "standing height (m)",
            f"{c.kestrel_standing_height_m:.4f}",
            f"{c.mujoco_standing_height_m:.4f}",
        ),
    ]
    return "\n".join(lines)


def verdict(c: replay.Comparison) -> str:
    """Issue 15's check, in words."""
    ok = c.speed_ratio >= REQUIRED_SPEED_RATIO and not c.mujoco.fell and not c.kestrel.fell
    word = "passes" if ok else "FAILS"
    return (
        f"mujoco / kestrel speed {c.speed_ratio:.3f}, standing height {c.height_ratio:.4f}: "
        f"{word} the sim-to-sim check (speed ratio >= {REQUIRED_SPEED_RATIO}, no fall)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="a gait config (configs/gait.toml)")
    parser.add_argument("--params", help="a params.toml (default: the config's initial gait)")
    parser.add_argument("--seconds", type=float, help="walk length (default: env.episode_s)")
    parser.add_argument(
        "--friction", type=float, help="friction in both engines (default: mid env.friction)"
    )
    parser.add_argument(
        "--set",
        type=parse_set,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a config override, as kestrel's --set",
    )
    parser.add_argument("--json", action="store_true", help="print the comparison as JSON")
    args = parser.parse_args()

    task = kestrel_rl.GaitTask.from_config(args.config, overrides=dict(args.set))
    params = task.initial if args.params is None else replay.load_params(args.params, task)
    c = replay.compare(task, params, seconds=args.seconds, friction=args.friction)
    if args.json:
        print(json.dumps(c.as_dict(), indent=2))
        return
    setup = task.replay_setup()
    seconds = setup["episode_s"] if args.seconds is None else args.seconds
    print(
        f"gait {args.params or '(initial)'} on {args.config}: {seconds:g} s walk, control "
        f"period {setup['control_dt']:g} s, dt {setup['dt']:g} s, kestrel with "
        f"{setup['solver_iterations']} solver iteration(s), flat ground, friction {c.friction:g}"
    )
    for warning in setup["warnings"]:
        print(f"warning (kestrel's loader; MuJoCo reads the URDF as written): {warning}")
    print(table(c))
    print(verdict(c))


if __name__ == "__main__":
    main()
