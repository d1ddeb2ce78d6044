"""A sim-to-sim check: kestrel's gaits replayed in MuJoCo, and compared with kestrel's own run.

A gait that only walks in rapier exploits the simulator. This module rebuilds the robot in
MuJoCo (the ``mujoco`` package, which reads the URDF or MJCF file itself), drives it with the joint
targets kestrel's open-loop gait controller sends (``GaitTask.gait_targets``) through the
same servo model, and measures what kestrel's env measures: forward distance and speed,
falls, servo saturation, torso tilt, and the height the robot stands at.

What is the same in both engines (taken from ``GaitTask.replay_setup()``):

- the file's links (bodies), masses, inertias and joints; a free-floating base (an MJCF's own
  free joint); flat ground. An MJCF's own actuators are switched off (the servo model below
  drives its joints) and its mesh geoms, textures and materials are left out (kestrel
  collides with primitive shapes; the meshes of a Menagerie model are visual);
- the servo model, evaluated in Python at every physics step exactly as kestrel's
  ``QuadrupedEnv::drive`` does: the target clamped into the joint limits, the PD torque
  ``kp (target - q) + kd (reference - qdot)``, where the velocity reference is the clamped
  targets' rate over the last control period, at most the no-load speed (zero on the first,
  and with ``velocity_feedforward`` off), capped at the available torque (``effort`` scaled by
  ``1 - |qdot| / velocity`` while driving along the motion, the full ``effort`` while
  braking), applied as a joint torque (no MuJoCo actuators, so nothing else clamps it);
- each joint's damping, rotor armature and dry friction (``frictionloss``); the physics
  step and control period;
- the contact model's shapes: foot spheres and the base's own shapes touch the ground, the
  leg segments touch nothing and the robot never touches itself; one Coulomb friction
  coefficient on every contact, no torsional or rolling friction (``condim`` 3);
- the start (the gait's starting posture, level, the lowest foot 2 mm above the ground) and
  the measures (the hip centre's progress along the initial walking direction; a fall is a
  tilt past ``fall_max_tilt_deg`` or the hips below ``fall_min_height_m``).

What differs is the engines themselves: rapier (kestrel's ``solver_iterations``, 1 by default)
solves the servo's PD as an implicit motor constraint within the torque cap, MuJoCo gets the
explicit torque computed above; MuJoCo's contacts are soft (``solref`` below) and its solver
converges, rapier's is an iterative impulse solver. Differences in speed measure those.

Import it explicitly (``import kestrel_rl.mujoco``): it needs ``pip install mujoco``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass
from os import PathLike
from typing import Any

import mujoco
import numpy as np

__all__ = [
    "Comparison",
    "Episode",
    "MujocoQuadruped",
    "ServoModel",
    "build_model",
    "compare",
    "load_params",
    "play_kestrel",
    "play_mujoco",
]

#: Height of the lowest foot above the ground at the start, m (kestrel's reset).
START_CLEARANCE_M = 0.002

#: Contact bits: robot shapes touch the floor, never each other (kestrel turns self
#: contacts off).
_ROBOT_BITS, _FLOOR_BITS = 2, 1


@dataclass(frozen=True)
class Episode:
    """What one engine measured over one episode of joint targets."""

    engine: str
    steps: int
    time_s: float
    distance_m: float
    speed_m_s: float
    fell: bool
    #: Fraction of joint-substeps where the PD torque exceeded the available torque.
    saturation: float
    max_tilt_deg: float


@dataclass(frozen=True)
class Comparison:
    """One gait in both engines: the walk, and the height each stands at in its posture."""

    kestrel: Episode
    mujoco: Episode
    kestrel_standing_height_m: float
    mujoco_standing_height_m: float
    friction: float

    @property
    def speed_ratio(self) -> float:
        """MuJoCo's speed over kestrel's."""
        return self.mujoco.speed_m_s / self.kestrel.speed_m_s

    @property
    def height_ratio(self) -> float:
        """MuJoCo's standing height over kestrel's."""
        return self.mujoco_standing_height_m / self.kestrel_standing_height_m

    def as_dict(self) -> dict[str, Any]:
        """Plain values, for JSON."""
        out = asdict(self)
        out["speed_ratio"] = self.speed_ratio
        out["height_ratio"] = self.height_ratio
        return out


class ServoModel:
    """kestrel's servo: a PD position loop whose torque a DC motor's torque-speed line caps."""

    def __init__(self, setup: dict[str, Any]):
        servos = setup["servos"]
        self.effort = np.array([s["effort_nm"] for s in servos])
        # An MJCF servo has no motor speed: infinite, which JSON carries as null.
        self.velocity = np.array(
            [np.inf if s["velocity_rad_s"] is None else s["velocity_rad_s"] for s in servos],
            dtype=float,
        )
        self.kp = np.array([s["kp"] for s in servos])
        self.kd = np.array([s["kd"] for s in servos])
        self.lower, self.upper = np.array([s["limits_rad"] for s in servos]).T
        self.torque_speed_line = bool(setup["servo_line"])
        self.velocity_feedforward = bool(setup["velocity_feedforward"])
        self.control_dt = float(setup["control_dt"])
        self.previous: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the last targets (an episode starts with no velocity reference)."""
        self.previous = None

    def reference(self, targets: np.ndarray) -> np.ndarray:
        """The velocity reference of one control step's ``targets`` (kestrel's
        ``QuadrupedEnv::velocity_reference``); call once per control step."""
        clamped = np.clip(targets, self.lower, self.upper)
        reference = np.zeros_like(clamped)
        if not self.velocity_feedforward:
            return reference
        if self.previous is not None:
            with np.errstate(invalid="ignore"):
                rate = (clamped - self.previous) / self.control_dt
                rate = np.clip(rate, -self.velocity, self.velocity)
            reference = np.where(np.isfinite(rate), rate, 0.0)
        self.previous = clamped
        return reference

    def torques(
        self, targets: np.ndarray, reference: np.ndarray, q: np.ndarray, qd: np.ndarray
    ) -> tuple[np.ndarray, int]:
        """The motor torques at joint angles ``q`` and speeds ``qd``, and how many joints
        asked for more than the motor had (kestrel's saturation count)."""
        # A non-finite target holds the joint where it is, as kestrel does.
        target = np.where(np.isfinite(targets), np.clip(targets, self.lower, self.upper), q)
        pd = self.kp * (target - q) + self.kd * (reference - qd)
        available = self.effort
        if self.torque_speed_line:
            # Back-EMF takes torque only while the motor drives along the motion.
            line = self.effort * np.clip(1.0 - np.abs(qd) / self.velocity, 0.0, 1.0)
            available = np.where(pd * qd > 0.0, line, self.effort)
        saturated = int(np.count_nonzero(np.abs(pd) > available))
        return np.clip(pd, -available, available), saturated


def build_model(
    setup: dict[str, Any], friction: float, contact_timeconst_s: float | None = None
) -> mujoco.MjModel:
    """The robot of ``setup`` (``GaitTask.replay_setup()``) in MuJoCo: its URDF or MJCF with a
    free base on a flat floor, kestrel's joint damping, armature, friction, time step, contact
    shapes and one friction coefficient ``friction``; an MJCF's actuators produce no force.

    MuJoCo's default integrator, semi-implicit Euler (as rapier's; joint damping implicit).
    ``implicitfast`` gives the same numbers to the last digit here: with the torques applied
    directly there are no actuator derivatives for it to treat implicitly. Contacts get
    ``solref = (contact_timeconst_s, 1)``, critically damped; the default is the stiffest
    MuJoCo recommends, twice the time step (0.02 s, MuJoCo's own default, changes speeds by
    1% or less).
    """
    spec = mujoco.MjSpec.from_file(str(setup["robot_file"]))
    spec.option.timestep = setup["dt"]
    if setup["robot_format"] == "mjcf":
        _drop_visual_assets(spec)
    else:
        spec.body(setup["base_link"]).add_freejoint(name="base")
    for foot in setup["feet"]:
        _name_foot(spec, foot["link"])
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[50.0, 50.0, 0.1])
    model = spec.compile()
    # The file's actuators (an MJCF's position servos) produce no force: the servo model
    # computes the joint torques itself.
    model.actuator_gainprm[:] = 0.0
    model.actuator_biasprm[:] = 0.0
    _set_joint_dynamics(model, setup)
    timeconst = 2.0 * setup["dt"] if contact_timeconst_s is None else contact_timeconst_s
    _set_contacts(model, setup, friction, timeconst)
    return model


def _drop_visual_assets(spec: mujoco.MjSpec) -> None:
    """An MJCF without its mesh geoms, meshes, textures and materials: kestrel collides with
    the primitive geoms alone, and a model's mesh files (visual in the Menagerie's
    quadrupeds) need not be there."""
    for geom in [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH]:
        spec.delete(geom)
    for geom in spec.geoms:
        geom.material = ""
    for asset in [*spec.meshes, *spec.materials, *spec.textures]:
        spec.delete(asset)


def base_qpos_address(model: mujoco.MjModel, base_link: str) -> int:
    """Where the base's free joint (kestrel's ``base``, or an MJCF's own) starts in qpos."""
    body = model.body(base_link)
    for j in range(body.jntadr[0], body.jntadr[0] + body.jntnum[0]):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            return int(model.jnt_qposadr[j])
    raise ValueError(f"body {base_link!r} has no free joint")


def _name_foot(spec: mujoco.MjSpec, link: str) -> None:
    """Names the foot link's contact sphere ``foot:LINK``: the URDF importer fuses the foot
    into the lower leg, and the name finds it there."""
    spheres = [g for g in spec.body(link).geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
    if len(spheres) != 1:
        raise ValueError(f"foot link {link!r} has {len(spheres)} collision spheres, expected 1")
    spheres[0].name = f"foot:{link}"


def _set_joint_dynamics(model: mujoco.MjModel, setup: dict[str, Any]) -> None:
    """kestrel's damping, armature and dry friction on each leg joint, and no joint-level
    torque clamp (the importer turns URDF ``effort`` into one; the servo model caps the torque
    itself)."""
    for servo in setup["servos"]:
        joint = model.joint(servo["joint"])
        model.dof_damping[joint.dofadr] = servo["damping_nms"]
        model.dof_armature[joint.dofadr] = servo["armature"]
        model.dof_frictionloss[joint.dofadr] = servo["friction_nm"]
        model.jnt_actfrclimited[joint.id] = 0


def _set_contacts(
    model: mujoco.MjModel, setup: dict[str, Any], friction: float, timeconst_s: float
) -> None:
    """kestrel's contact shapes: the feet and the base's shapes touch the floor; the rest of
    the robot touches nothing. One sliding friction coefficient everywhere (MuJoCo combines
    two geoms' by the maximum, rapier kestrel's by the mean: equal values agree)."""
    base = model.body(setup["base_link"]).id
    feet = {model.geom(f"foot:{foot['link']}").id for foot in setup["feet"]}
    floor = model.geom("floor").id
    for g in range(model.ngeom):
        on_base = model.body_weldid[model.geom_bodyid[g]] == model.body_weldid[base]
        if g == floor:
            model.geom_contype[g], model.geom_conaffinity[g] = _FLOOR_BITS, _ROBOT_BITS
        elif g in feet or on_base:
            model.geom_contype[g], model.geom_conaffinity[g] = _ROBOT_BITS, _FLOOR_BITS
        else:
            model.geom_contype[g], model.geom_conaffinity[g] = 0, 0
        model.geom_condim[g] = 3
        model.geom_friction[g] = [friction, 0.0, 0.0]
        model.geom_solref[g] = [timeconst_s, 1.0]


class MujocoQuadruped:
    """The robot in MuJoCo, stepped one control period at a time through the servo model."""

    def __init__(self, setup: dict[str, Any], model: mujoco.MjModel):
        self.setup = setup
        self.model = model
        self.data = mujoco.MjData(model)
        self.servo = ServoModel(setup)
        joints = [model.joint(s["joint"]) for s in setup["servos"]]
        self.qpos_index = np.array([j.qposadr[0] for j in joints])
        self.dof_index = np.array([j.dofadr[0] for j in joints])
        self.base = model.body(setup["base_link"]).id
        self.base_qpos = base_qpos_address(model, setup["base_link"])
        self.feet = [model.geom(f"foot:{f['link']}").id for f in setup["feet"]]
        # The body frame's axes (forward, left, up) as columns, in the base link's frame.
        self.body_axes = np.array(setup["body_frame"]).T
        self.hip_centre_local = np.array(setup["hip_centre_m"])
        self.saturated = 0
        self.joint_substeps = 0

    def reset(self, posture: np.ndarray) -> None:
        """Standing in ``posture`` (clamped into the joint limits), level and at rest, the
        lowest foot ``START_CLEARANCE_M`` above the floor: kestrel's reset."""
        mujoco.mj_resetData(self.model, self.data)
        posture = np.clip(posture, self.servo.lower, self.servo.upper)
        self.data.qpos[self.qpos_index] = posture
        self.data.qpos[self.base_qpos : self.base_qpos + 7] = [0, 0, 0, 1, 0, 0, 0]
        mujoco.mj_kinematics(self.model, self.data)
        lowest = min(self.data.geom_xpos[g][2] - self.model.geom_size[g][0] for g in self.feet)
        self.data.qpos[self.base_qpos + 2] = START_CLEARANCE_M - lowest
        mujoco.mj_forward(self.model, self.data)
        self.servo.reset()
        self.saturated = 0
        self.joint_substeps = 0

    def control_step(self, targets: np.ndarray) -> None:
        """One control period of ``targets``: the servo model at every physics step."""
        reference = self.servo.reference(targets)
        for _ in range(self.setup["control_substeps"]):
            q = self.data.qpos[self.qpos_index]
            qd = self.data.qvel[self.dof_index]
            torque, saturated = self.servo.torques(targets, reference, q, qd)
            self.data.qfrc_applied[self.dof_index] = torque
            self.saturated += saturated
            self.joint_substeps += len(torque)
            mujoco.mj_step(self.model, self.data)

    def body_rotation(self) -> np.ndarray:
        """The body frame's (forward, left, up) world rotation, as a matrix."""
        return self.data.xmat[self.base].reshape(3, 3) @ self.body_axes

    def hip_centre(self) -> np.ndarray:
        """The hip centre in the world, m: the point kestrel reports and scores."""
        base_rotation = self.data.xmat[self.base].reshape(3, 3)
        return self.data.xpos[self.base] + base_rotation @ self.hip_centre_local

    def tilt_rad(self) -> float:
        """The larger of the torso's roll and pitch, as kestrel computes them."""
        forward, left, up = self.body_rotation().T
        pitch = math.asin(np.clip(-forward[2], -1.0, 1.0))
        roll = math.asin(np.clip(left[2], -1.0, 1.0))
        if up[2] < 0.0:
            roll = math.pi - roll  # upside down: rolled over
        return max(abs(roll), abs(pitch))

    def walking_direction(self) -> np.ndarray:
        """The body's forward axis made horizontal (world x if it points straight up)."""
        forward = self.body_rotation()[:, 0]
        horizontal = np.array([forward[0], forward[1], 0.0])
        norm = np.linalg.norm(horizontal)
        return horizontal / norm if norm > 1e-12 else np.array([1.0, 0.0, 0.0])

    def state_is_finite(self) -> bool:
        """Whether the simulation is still sane (no NaN, nothing flung away)."""
        return bool(
            np.all(np.isfinite(self.data.qpos))
            and np.all(np.isfinite(self.data.qvel))
            and np.linalg.norm(self.data.qpos[:3]) < 1e4
        )


def play_mujoco(
    setup: dict[str, Any],
    targets: np.ndarray,
    friction: float,
    initial: np.ndarray | None = None,
    contact_timeconst_s: float | None = None,
) -> tuple[Episode, np.ndarray]:
    """MuJoCo's episode of ``targets`` (``[steps, joints]``, one row per control step, a
    column per actuated joint in ``setup["servos"]`` order, as ``GaitTask.gait_targets`` gives
    them), standing first in ``initial`` (default: row 0), stopped at a fall; and the hip
    centre after the reset and after every step (``[n, 3]``). ``contact_timeconst_s``: see
    :func:`build_model`.
    """
    robot = MujocoQuadruped(setup, build_model(setup, friction, contact_timeconst_s))
    targets = np.asarray(targets, dtype=np.float64)
    robot.reset(targets[0] if initial is None else np.asarray(initial, dtype=np.float64))
    start, forward = robot.hip_centre(), robot.walking_direction()
    max_tilt = math.radians(setup["fall_max_tilt_deg"])
    hips, tilts, fell, diverged = [start], [0.0], False, False
    for row in targets:
        robot.control_step(row)
        if not robot.state_is_finite():
            fell = diverged = True
            break
        hips.append(robot.hip_centre())
        tilts.append(robot.tilt_rad())
        fell = bool(tilts[-1] > max_tilt or hips[-1][2] < setup["fall_min_height_m"])
        if fell:
            break
    # The steps taken, the diverged one included; a diverged episode walked nowhere (kestrel).
    steps = len(hips) - 1 + int(diverged)
    time_s = steps * setup["control_dt"]
    distance = 0.0 if diverged else float((hips[-1] - start) @ forward)
    episode = Episode(
        engine="mujoco",
        steps=steps,
        time_s=time_s,
        distance_m=distance,
        speed_m_s=distance / time_s if time_s > 0 else 0.0,
        fell=fell,
        saturation=robot.saturated / max(robot.joint_substeps, 1),
        max_tilt_deg=math.degrees(max(tilts)),
    )
    return episode, np.array(hips)


def play_kestrel(
    task: Any, targets: np.ndarray, friction: float, initial: np.ndarray | None = None
) -> tuple[Episode, np.ndarray]:
    """kestrel's episode of the same targets (``GaitTask.play``), as :func:`play_mujoco`
    reports it."""
    played = task.play(targets, initial=initial, friction=friction)
    m = played["metrics"]
    episode = Episode(
        engine="kestrel",
        steps=m["steps"],
        time_s=m["time_s"],
        distance_m=m["distance_m"],
        speed_m_s=m["speed_m_s"],
        fell=m["fell"],
        saturation=m["saturation"],
        max_tilt_deg=m["max_tilt_deg"],
    )
    return episode, played["hip_position_m"].astype(np.float64)


def standing_targets(task: Any, params: np.ndarray, seconds: float) -> np.ndarray:
    """The gait's starting posture held for ``seconds``."""
    steps = max(1, round(seconds / task.replay_setup()["control_dt"]))
    return np.tile(task.starting_posture(params), (steps, 1))


def compare(
    task: Any,
    params: np.ndarray,
    seconds: float | None = None,
    friction: float | None = None,
    stand_s: float = 1.0,
    contact_timeconst_s: float | None = None,
) -> Comparison:
    """The gait of ``params`` in both engines on flat ground with friction ``friction``
    (default: the middle of the config's range): a ``seconds`` walk (default: the held-out
    episode length), and the hip height after standing ``stand_s`` in the starting posture."""
    setup = task.replay_setup()
    if friction is None:
        friction = 0.5 * sum(setup["friction"])
    walk = task.gait_targets(params, seconds)
    stand = standing_targets(task, params, stand_s)
    mujoco_options = {"contact_timeconst_s": contact_timeconst_s}
    kestrel_walk, _ = play_kestrel(task, walk, friction)
    mujoco_walk, _ = play_mujoco(setup, walk, friction, **mujoco_options)
    _, kestrel_stand = play_kestrel(task, stand, friction)
    _, mujoco_stand = play_mujoco(setup, stand, friction, **mujoco_options)
    return Comparison(
        kestrel=kestrel_walk,
        mujoco=mujoco_walk,
        kestrel_standing_height_m=float(kestrel_stand[-1][2]),
        mujoco_standing_height_m=float(mujoco_stand[-1][2]),
        friction=float(friction),
    )


def load_params(path: str | PathLike[str], task: Any) -> np.ndarray:
    """A ``params.toml`` (what ``kestrel gait`` writes, ``kestrel eval --params`` reads) as the
    task's parameter vector."""
    with open(path, "rb") as f:
        table = tomllib.load(f)
    if table.get("task") != task.name:
        raise ValueError(f"{path}: key `task` is {table.get('task')!r}, expected {task.name!r}")
    params = table.get("params", {})
    unknown = set(params) - set(task.param_names)
    missing = [n for n in task.param_names if n not in params]
    if unknown or missing:
        raise ValueError(f"{path}: unknown {sorted(unknown)}, missing {missing} in [params]")
    return np.array([float(params[n]) for n in task.param_names])
