"""kestrel bench's MuJoCo figure: MuJoCo stepping kestrel's robot through kestrel's trot.

Reads one JSON object on stdin, written by `kestrel bench` (src/commands/bench/mujoco.rs):
the URDF text, its base link and feet, the 12 servos (joint, kp, kd, effort, damping), the
rotor armature, the physics step, the physics steps per control step, the friction, and the
joint targets of one trotting episode as kestrel's gait controller sent them (one row of 12
per control step). Builds the robot as kestrel_rl.mujoco.build_model does (a free base on a
flat floor, kestrel's damping and armature, only the feet and the base's shapes touching the
floor, one friction coefficient, condim 3), drives the joints with MuJoCo position actuators
(kestrel's kp and kd, its effort as the force range), and times the episode `repeats` times
from the same standing start: per control step the targets are set and `mj_step` runs that
control step's physics steps in C, so Python costs one call per control step. Prints one JSON
object: {"mujoco_version", "steps_per_s": [one per repeat]}.
"""

import json
import os
import sys
import tempfile
import time

import mujoco
import numpy as np


def build(setup):
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, "robot.urdf")
        with open(path, "w", encoding="utf-8") as f:
            f.write(setup["urdf"])
        spec = mujoco.MjSpec.from_file(path)
    spec.option.timestep = setup["dt"]
    spec.body(setup["base_link"]).add_freejoint(name="base")
    for link in setup["feet"]:
        spheres = [g for g in spec.body(link).geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
        spheres[0].name = "foot:" + link
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[50, 50, 0.1])
    for servo in setup["servos"]:
        actuator = spec.add_actuator()
        actuator.name = "servo:" + servo["joint"]
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.target = servo["joint"]
        actuator.gainprm[0] = servo["kp"]
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[1] = -servo["kp"]
        actuator.biasprm[2] = -servo["kd"]
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-servo["effort"], servo["effort"]]
    model = spec.compile()
    for servo in setup["servos"]:
        joint = model.joint(servo["joint"])
        model.dof_damping[joint.dofadr] = servo["damping"]
        model.dof_armature[joint.dofadr] = setup["armature"]
        model.jnt_actfrclimited[joint.id] = 0
    base = model.body_weldid[model.body(setup["base_link"]).id]
    feet = {model.geom("foot:" + link).id for link in setup["feet"]}
    floor = model.geom("floor").id
    for g in range(model.ngeom):
        touches = g in feet or model.body_weldid[model.geom_bodyid[g]] == base
        if g == floor:
            model.geom_contype[g], model.geom_conaffinity[g] = 2, 1
        elif touches:
            model.geom_contype[g], model.geom_conaffinity[g] = 1, 2
        else:
            model.geom_contype[g], model.geom_conaffinity[g] = 0, 0
        model.geom_condim[g] = 3
        model.geom_friction[g] = [setup["friction"], 0.0, 0.0]
        model.geom_solref[g] = [2.0 * setup["dt"], 1.0]
    return model, feet


def reset(model, data, feet, setup, posture):
    """Standing in the first targets, level, the lowest foot 2 mm above the floor."""
    mujoco.mj_resetData(model, data)
    joints = [model.joint(s["joint"]).qposadr[0] for s in setup["servos"]]
    data.qpos[joints] = posture
    base = model.joint("base").qposadr[0]
    data.qpos[base : base + 7] = [0, 0, 0, 1, 0, 0, 0]
    mujoco.mj_kinematics(model, data)
    lowest = min(data.geom_xpos[g][2] - model.geom_size[g][0] for g in feet)
    data.qpos[base + 2] = 0.002 - lowest
    mujoco.mj_forward(model, data)


def main():
    setup = json.load(sys.stdin)
    model, feet = build(setup)
    data = mujoco.MjData(model)
    targets = np.array(setup["targets"], dtype=np.float64)
    substeps = int(setup["control_substeps"])
    rates = []
    for _ in range(int(setup["repeats"])):
        reset(model, data, feet, setup, targets[0])
        start = time.perf_counter()
        for row in targets:
            data.ctrl[:] = row
            mujoco.mj_step(model, data, nstep=substeps)
        seconds = time.perf_counter() - start
        rates.append(len(targets) * substeps / seconds)
    print(json.dumps({"mujoco_version": mujoco.__version__, "steps_per_s": rates}))


if __name__ == "__main__":
    main()
