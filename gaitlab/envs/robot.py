"""Loading Cassie, installing the paper's PD law as MuJoCo actuators, and named state accessors."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from gaitlab.envs import constants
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
    _check_names(model, path)
    _apply_sim_options(model, sim)
    _install_pd(model, robot)
    return model


def _check_names(model: mujoco.MjModel, path: Path) -> None:
    missing = [name for name in constants.OBSERVED_JOINTS if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name) < 0]
    missing += [name for name in constants.MOTORS if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name) < 0]
    missing += [name for name in (constants.PELVIS_BODY, *constants.FOOT_BODIES)
                if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) < 0]
    if missing:
        raise ModelLoadError(f"{path}: not a Cassie model; missing {', '.join(missing)}")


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
    """tau = kp (q_target - q) - kd qdot at every physics step, inside MuJoCo.

    A joint motor's length is gear*q and its force is scaled by gear, so with ctrl = q_target the
    affine actuator force = kp/g ctrl - kp/g^2 length - kd/g^2 velocity is tau/g, the motor-side
    torque, which forcerange clips to the motor's limit (the MJCF's original ctrlrange).
    """
    kp = np.tile(robot.kp, 2)
    kd = np.tile(robot.kd, 2)
    for i, name in enumerate(constants.MOTORS):
        actuator = model.actuator(name)
        gear = actuator.gear[0]
        torque_limit = np.abs(actuator.ctrlrange).max()
        actuator.gaintype[0] = mujoco.mjtGain.mjGAIN_FIXED
        actuator.gainprm[:] = 0.0
        actuator.gainprm[0] = kp[i] / gear
        actuator.biastype[0] = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.biasprm[:] = 0.0
        actuator.biasprm[1] = -kp[i] / gear**2
        actuator.biasprm[2] = -kd[i] / gear**2
        actuator.forcerange[:] = (-torque_limit, torque_limit)
        model.actuator_forcelimited[actuator.id] = 1
        model.actuator_ctrllimited[actuator.id] = 0


@dataclass(frozen=True)
class CassieLayout:
    """Where Cassie's named quantities live in a compiled model's arrays."""

    pelvis_body: int
    foot_bodies: np.ndarray  # body ids [left, right]
    root_qpos: slice  # [x, y, z, qw, qx, qy, qz]
    root_qvel: slice  # [vx, vy, vz] world, [wx, wy, wz] pelvis frame
    joint_qpos: np.ndarray  # the 14 observed joints
    joint_qvel: np.ndarray
    shin_qpos: np.ndarray
    motor_actuators: np.ndarray  # actuator ids in action order
    foot_geoms: tuple[frozenset, frozenset]  # collision geoms of each foot body
    home_qpos: np.ndarray
    hip_pitch_qpos: np.ndarray  # [left, right]

    @classmethod
    def of(cls, model: mujoco.MjModel) -> "CassieLayout":
        pelvis = model.body(constants.PELVIS_BODY).id
        first_joint = model.body_jntadr[pelvis]
        qpos_start = model.jnt_qposadr[first_joint]
        qvel_start = model.jnt_dofadr[first_joint]
        joints = [model.joint(name) for name in constants.OBSERVED_JOINTS]
        feet = np.array([model.body(name).id for name in constants.FOOT_BODIES])
        home = model.qpos0.copy()
        home[qpos_start:qpos_start + 7] = constants.HOME_ROOT
        for name, values in constants.HOME_JOINTS.items():
            joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if joint_id >= 0:
                adr = model.jnt_qposadr[joint_id]
                home[adr:adr + len(values)] = values
        return cls(
            pelvis_body=pelvis,
            foot_bodies=feet,
            root_qpos=slice(qpos_start, qpos_start + 7),
            root_qvel=slice(qvel_start, qvel_start + 6),
            joint_qpos=np.array([j.qposadr[0] for j in joints]),
            joint_qvel=np.array([j.dofadr[0] for j in joints]),
            shin_qpos=np.array([model.joint(name).qposadr[0] for name in constants.SHIN_JOINTS]),
            motor_actuators=np.array([model.actuator(name).id for name in constants.MOTORS]),
            foot_geoms=tuple(frozenset(np.flatnonzero(model.geom_bodyid == foot)) for foot in feet),
            home_qpos=home,
            hip_pitch_qpos=np.array([model.joint(f"{side}-hip-pitch").qposadr[0] for side in constants.SIDES]),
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


GROUND_PROBE_RANGE = 1.0  # m: farther than this, a foot counts as nowhere near the ground


def foot_ground_distances(model: mujoco.MjModel, qpos: np.ndarray, layout: CassieLayout) -> np.ndarray:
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
