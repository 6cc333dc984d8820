"""Loading a biped (conf/robot), installing the paper's PD law as MuJoCo actuators, and where its named
quantities live in the compiled arrays."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from gaitlab.errors import ConfigError, ModelLoadError
from gaitlab.schema import RobotConfig, SimConfig

INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "rk4": mujoco.mjtIntegrator.mjINT_RK4,
               "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT, "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}
SOLVERS = {"pgs": mujoco.mjtSolver.mjSOL_PGS, "cg": mujoco.mjtSolver.mjSOL_CG, "newton": mujoco.mjtSolver.mjSOL_NEWTON}
# MuJoCo resets MjData and counts one of these when the state diverges.
INSTABILITY_WARNINGS = np.array([mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
                                 mujoco.mjtWarning.mjWARN_BADQVEL], dtype=int)


def mjcf_path(robot: RobotConfig) -> Path:
    """The robot's MJCF: `robot.mjcf`, or MuJoCo Menagerie's model (downloaded on first use)."""
    if robot.mjcf is not None:
        path = Path(robot.mjcf)
        if not path.is_file():
            raise ModelLoadError(f"robot.mjcf={robot.mjcf}: no such file")
        return path
    import mujoco_menagerie

    try:
        return mujoco_menagerie.get(robot.menagerie_model).xml(robot.menagerie_entry)
    except (mujoco_menagerie.MenagerieError, OSError) as error:
        raise ModelLoadError(
            f"could not get {robot.menagerie_model!r} from MuJoCo Menagerie ({error}); connect to the "
            "network once so it can be downloaded and cached, or set MENAGERIE_ROOT to a Menagerie "
            "checkout, or pass robot.mjcf=PATH"
        ) from None


def build_model(robot: RobotConfig, sim: SimConfig) -> mujoco.MjModel:
    """Compiles the robot with the sim preset's options and the PD law as actuator gain and bias."""
    path = mjcf_path(robot)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        if not any(geom.type == mujoco.mjtGeom.mjGEOM_PLANE for geom in spec.geoms):
            # A robot-only MJCF (e.g. Menagerie's cassie.xml) still needs ground to walk on.
            spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.125],
                                    contype=1, conaffinity=15, condim=3)
        model = spec.compile()
    except (ValueError, mujoco.FatalError) as error:
        raise ModelLoadError(f"{path}: MuJoCo could not compile it: {str(error).splitlines()[0]}") from None
    _check_names(model, path, robot)
    _apply_sim_options(model, sim)
    _install_pd(model, robot)
    return model


def _check_names(model: mujoco.MjModel, path: Path, robot: RobotConfig) -> None:
    """Every name the robot's config gives is in the model, or one line names the missing ones."""
    wanted = [(mujoco.mjtObj.mjOBJ_JOINT, robot.observed_joints + robot.spring_joints + robot.hip_pitch_joints),
              (mujoco.mjtObj.mjOBJ_ACTUATOR, robot.motors), (mujoco.mjtObj.mjOBJ_BODY, [robot.base_body, *robot.feet])]
    missing = list(dict.fromkeys(name for kind, names in wanted for name in names if mujoco.mj_name2id(model, kind, name) < 0))
    if missing:
        raise ModelLoadError(f"{path}: not a model of robot={robot.name}; it has no {', '.join(missing)}")


def _apply_sim_options(model: mujoco.MjModel, sim: SimConfig) -> None:
    model.opt.timestep = sim.timestep
    if sim.integrator is not None:
        model.opt.integrator = _lookup(INTEGRATORS, sim.integrator, "sim.integrator")
    if sim.solver is not None:
        model.opt.solver = _lookup(SOLVERS, sim.solver, "sim.solver")
    if sim.iterations is not None:
        model.opt.iterations = sim.iterations
    if sim.ls_iterations is not None:
        model.opt.ls_iterations = sim.ls_iterations


def _lookup(table: dict, name: str, key: str):
    try:
        return table[name.lower()]
    except KeyError:
        raise ConfigError(f"{key}={name}: must be one of: {', '.join(table)}") from None


def _install_pd(model: mujoco.MjModel, robot: RobotConfig) -> None:
    """tau = kp (q_target - q) - kd qdot at every physics step, inside MuJoCo: on each of `robot.motors`
    with its gains, and on every other actuator with `robot.held_kp` and `held_kd` (the env holds
    those at the standing pose).

    A joint actuator's length is gear*q and its force is scaled by gear, so with ctrl = q_target the
    affine actuator force = kp/g ctrl - kp/g^2 length - kd/g^2 velocity is tau/g, the actuator-side
    torque, which forcerange clips to the limit: `robot.torque_limits` (joint side), else a motor's
    ctrlrange (Cassie's MJCF gives its motor torques there), else the actuator's forcerange, else the
    joint's actuatorfrcrange; an actuator with none of them is refused in one line.
    """
    motors = {name: i for i, name in enumerate(robot.motors)}
    for actuator_id in range(model.nu):
        actuator = model.actuator(actuator_id)
        i = motors.get(actuator.name)
        gear = actuator.gear[0]
        joint = actuator.trnid[0]
        is_motor = actuator.gaintype[0] == mujoco.mjtGain.mjGAIN_FIXED and actuator.biastype[0] == mujoco.mjtBias.mjBIAS_NONE
        if i is not None and robot.torque_limits is not None:
            torque_limit = robot.torque_limits[i] / abs(gear)
        elif is_motor and model.actuator_ctrllimited[actuator_id]:
            torque_limit = np.abs(actuator.ctrlrange).max()  # a motor: its ctrl is its torque
        elif model.actuator_forcelimited[actuator_id]:
            torque_limit = np.abs(actuator.forcerange).max()
        elif model.jnt_actfrclimited[joint]:
            torque_limit = np.abs(model.jnt_actfrcrange[joint]).max() / abs(gear)
        else:
            raise ModelLoadError(f"robot={robot.name}: actuator {actuator.name} has no torque limit in the model; "
                                 "set robot.torque_limits")
        kp, kd = (robot.kp[i], robot.kd[i]) if i is not None else (robot.held_kp, robot.held_kd)
        actuator.gaintype[0] = mujoco.mjtGain.mjGAIN_FIXED
        actuator.gainprm[:] = 0.0
        actuator.gainprm[0] = kp / gear
        actuator.biastype[0] = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[:] = 0.0
        actuator.biasprm[1] = -kp / gear**2
        actuator.biasprm[2] = -kd / gear**2
        actuator.forcerange[:] = (-torque_limit, torque_limit)
        model.actuator_forcelimited[actuator.id] = 1
        model.actuator_ctrllimited[actuator.id] = 0


@dataclass(frozen=True)
class RobotLayout:
    """Where a robot's named quantities (conf/robot) live in a compiled model's arrays."""

    pelvis_body: int  # the base body
    foot_bodies: np.ndarray  # body ids [left, right]
    root_qpos: slice  # [x, y, z, qw, qx, qy, qz]
    root_qvel: slice  # [vx, vy, vz] world, [wx, wy, wz] base frame
    joint_qpos: np.ndarray  # the observed joints
    joint_qvel: np.ndarray
    spring_qpos: np.ndarray
    motor_actuators: np.ndarray  # actuator ids in action order
    held_actuators: np.ndarray  # every other actuator, held at the standing pose
    held_targets: np.ndarray  # their joints' standing positions (ctrl is the joint-side target)
    foot_geoms: tuple[frozenset, frozenset]  # every geom of each foot body (what touches the ground)
    ground_geoms: frozenset  # the world body's geoms: what a foot stands on
    sole_geoms: tuple[np.ndarray, np.ndarray]  # each foot's geoms that robot.foot_height_at=sole measures
    origin_over_sole: np.ndarray  # [left, right] m at `home`: each foot origin's height over its sole (sole only)
    home_qpos: np.ndarray
    hip_pitch_qpos: np.ndarray  # [left, right]

    @classmethod
    def of(cls, model: mujoco.MjModel, robot: RobotConfig) -> "RobotLayout":
        pelvis = model.body(robot.base_body).id
        first_joint = model.body_jntadr[pelvis]
        if first_joint < 0:
            raise ModelLoadError(f"robot.base_body={robot.base_body}: has no joint; name the body that carries "
                                 "the robot's floating base")
        qpos_start = model.jnt_qposadr[first_joint]
        qvel_start = model.jnt_dofadr[first_joint]
        joints = [model.joint(name) for name in robot.observed_joints]
        feet = np.array([model.body(name).id for name in robot.feet])
        home = model.qpos0.copy()
        home[qpos_start:qpos_start + 7] = robot.home_base
        for name, values in robot.home_joints.items():
            joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if joint_id >= 0:
                adr = model.jnt_qposadr[joint_id]
                home[adr:adr + len(values)] = values
        soles = tuple(_colliding_geoms(model, foot) for foot in feet)
        if robot.foot_height_at == "sole":
            for name, geoms in zip(robot.feet, soles):
                other = [mujoco.mjtGeom(model.geom_type[g]).name[7:].lower() for g in geoms
                         if model.geom_type[g] not in SOLE_SHAPES]
                problem = (f"collides with a {other[0]}, whose lowest point is not measured" if other
                           else None if geoms.size else "has no colliding geom")
                if problem:
                    raise ModelLoadError(f"robot.foot_height_at=sole: foot body {name} {problem} (a sole is measured on "
                                         "boxes, capsules, spheres and cylinders); use robot.foot_height_at=origin")
            standing = mujoco.MjData(model)
            standing.qpos[:] = home
            mujoco.mj_kinematics(model, standing)
            origin_over_sole = np.array([standing.xpos[foot, 2] - _lowest_point(model, standing, geoms)
                                         for foot, geoms in zip(feet, soles)])
        else:
            origin_over_sole = np.zeros(2)
        held = np.array(sorted(set(range(model.nu)) - {model.actuator(name).id for name in robot.motors}), dtype=int)
        return cls(
            pelvis_body=pelvis,
            foot_bodies=feet,
            root_qpos=slice(qpos_start, qpos_start + 7),
            root_qvel=slice(qvel_start, qvel_start + 6),
            joint_qpos=np.array([j.qposadr[0] for j in joints]),
            joint_qvel=np.array([j.dofadr[0] for j in joints]),
            spring_qpos=np.array([model.joint(name).qposadr[0] for name in robot.spring_joints], dtype=int),
            motor_actuators=np.array([model.actuator(name).id for name in robot.motors]),
            held_actuators=held,
            held_targets=np.array([home[model.jnt_qposadr[model.actuator_trnid[a, 0]]] for a in held], dtype=float),
            foot_geoms=tuple(frozenset(np.flatnonzero(model.geom_bodyid == foot)) for foot in feet),
            ground_geoms=frozenset(np.flatnonzero(model.geom_bodyid == 0)),
            sole_geoms=soles,
            origin_over_sole=origin_over_sole,
            home_qpos=home,
            hip_pitch_qpos=np.array([model.joint(name).qposadr[0] for name in robot.hip_pitch_joints]),
        )

    def stepping_qpos(self, model: mujoco.MjModel, spread: float, left_behind: bool) -> np.ndarray:
        """The standing pose with one leg `spread` rad of hip pitch behind and the other as far in front,
        set so that the lower foot (the one behind, tilted toe down with its leg) is as far from the
        ground as the standing pose's feet; the front one lands within two control steps."""
        if not spread:
            return self.home_qpos
        qpos = self.home_qpos.copy()
        qpos[self.hip_pitch_qpos] += (-spread, spread) if left_behind else (spread, -spread)
        lowering = foot_ground_distances(model, qpos, self).min() - foot_ground_distances(model, self.home_qpos, self).min()
        if not np.isfinite(lowering):
            raise ModelLoadError(f"task.stepping_pose needs the feet's collision geoms within {GROUND_PROBE_RANGE:g} m "
                                 "of a ground plane in the standing pose; this model has none")
        qpos[self.root_qpos.start + 2] -= lowering
        return qpos


def foot_heights(model: mujoco.MjModel, data: mujoco.MjData, layout: RobotLayout, robot: RobotConfig,
                 sole_share: float = 1.0) -> np.ndarray:
    """[left, right] foot heights h_foot (m), at the point `robot.foot_height_at` names, minus
    `robot.foot_height_offset`. Needs the poses of `data` (mj_kinematics) current.

    At the sole, `sole_share` < 1 (training along `robot.foot_height_ramp`) mixes in the rest: the
    origin, less its height over the sole at `home`, so that both read the same on a flat-standing foot.
    """
    if robot.foot_height_at == "origin":
        return data.xpos[layout.foot_bodies, 2] - robot.foot_height_offset
    sole = np.array([_lowest_point(model, data, geoms) for geoms in layout.sole_geoms])
    if sole_share < 1.0:
        origin = data.xpos[layout.foot_bodies, 2] - layout.origin_over_sole
        sole = sole_share * sole + (1.0 - sole_share) * origin
    return sole - robot.foot_height_offset


# Shapes whose lowest point is a closed form of the pose. Below its centre: a box, each half size times
# the vertical part of its axis; a sphere, its radius; a capsule, its half length times its axis' vertical
# part and its radius; a cylinder, the same half length and its radius times the horizontal part.
SOLE_SHAPES = tuple(int(shape) for shape in (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CAPSULE,
                                             mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CYLINDER))


def _lowest_point(model: mujoco.MjModel, data: mujoco.MjData, geoms: np.ndarray) -> float:
    axes_z = np.abs(data.geom_xmat[geoms].reshape(-1, 3, 3)[:, 2, :])  # row 2: each axis' vertical part
    size, shape = model.geom_size[geoms], model.geom_type[geoms]
    box = shape == mujoco.mjtGeom.mjGEOM_BOX
    cylinder = shape == mujoco.mjtGeom.mjGEOM_CYLINDER
    rounded = (shape == mujoco.mjtGeom.mjGEOM_CAPSULE) | cylinder | (shape == mujoco.mjtGeom.mjGEOM_SPHERE)
    along = np.where(rounded & (shape != mujoco.mjtGeom.mjGEOM_SPHERE), axes_z[:, 2] * size[:, 1], 0.0)
    across = np.where(cylinder, np.sqrt(np.clip(1.0 - axes_z[:, 2] ** 2, 0.0, 1.0)), 1.0) * size[:, 0]
    extent = np.where(box, (axes_z * size).sum(axis=1), along + across)
    return float(np.min(data.geom_xpos[geoms, 2] - extent))


def _colliding_geoms(model: mujoco.MjModel, body: int) -> np.ndarray:
    return np.flatnonzero((model.geom_bodyid == body) & ((model.geom_contype != 0) | (model.geom_conaffinity != 0)))


GROUND_PROBE_RANGE = 1.0  # m: farther than this, a foot counts as nowhere near the ground


def foot_ground_distances(model: mujoco.MjModel, qpos: np.ndarray, layout: RobotLayout) -> np.ndarray:
    """[left, right]: distance (m) from each foot's collision geoms to the ground planes at `qpos`, by
    MuJoCo's own geometry (negative: in the ground; inf: none within GROUND_PROBE_RANGE)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    planes = np.flatnonzero(model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE)
    distances = []
    for foot in layout.foot_geoms:
        colliding = [g for g in sorted(foot) if model.geom_contype[g] or model.geom_conaffinity[g]]
        found = [mujoco.mj_geomDistance(model, data, int(g), int(plane), GROUND_PROBE_RANGE, None)
                 for g in colliding for plane in planes]
        distances.append(min((d for d in found if d < GROUND_PROBE_RANGE), default=np.inf))
    return np.array(distances)


def instability_count(data: mujoco.MjData) -> int:
    """How often MuJoCo found a diverged state (and reset the data) so far."""
    return int(data.warning.number[INSTABILITY_WARNINGS].sum())
