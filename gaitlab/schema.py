"""The config's schema: typed dataclasses that OmegaConf checks a composed conf/ against.

The YAML files in conf/ hold every value; these dataclasses are only their types. Library code
takes a `Config`, never a raw DictConfig; gaitlab.config composes, checks and saves one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from omegaconf import MISSING

GROUPS = ("style", "command", "ablation", "ppo", "sim", "robot", "dynamics")


# A style or command value is a number (fixed, as in the paper) or a range [low, high] that each
# episode draws from uniformly (`style=range`, `command=range`; gaitlab.conditioning).
Value = Any  # float | [float, float]; OmegaConf's schemas cannot say "either"


@dataclass
class StyleConfig:
    """The reference's shape (eq. 11-12)."""

    name: str = MISSING
    clearance: Value = MISSING  # m, peak foot height h - dh
    double_support_ratio: Value = MISSING  # dh / h
    period: Value = MISSING  # s
    observed: bool = False  # the observation holds the style: a style-conditioned policy (style=range)

    @property
    def amplitude(self) -> float:
        """h of eq. 11 (m), of a fixed style."""
        return self.clearance / (1.0 - self.double_support_ratio)

    @property
    def offset(self) -> float:
        """dh of eq. 11 (m), of a fixed style."""
        return self.double_support_ratio * self.amplitude


STYLE_KEYS = ("clearance", "double_support_ratio", "period")
COMMAND_KEYS = ("vx", "vy")


@dataclass
class CommandConfig:
    name: str = MISSING
    vx: Value = MISSING  # m/s
    vy: Value = MISSING  # m/s


def is_range(value: Any) -> bool:
    """Whether a style or command value is a range [low, high] rather than a number."""
    return isinstance(value, (list, tuple))


def bounds(value: Any) -> tuple[float, float]:
    """(low, high) of a range; (value, value) of a number."""
    return (float(value[0]), float(value[1])) if is_range(value) else (float(value), float(value))


def ranged(section: "StyleConfig | CommandConfig") -> bool:
    """Whether a style or command holds any range (is drawn per episode), not only numbers."""
    keys = STYLE_KEYS if isinstance(section, StyleConfig) else COMMAND_KEYS
    return any(is_range(getattr(section, key)) for key in keys)


@dataclass
class AblationConfig:
    """Weights of eq. 1 and whether r_I is normalized (eq. 3)."""

    name: str = MISSING
    imitation_weight: float = MISSING
    performance_weight: float = MISSING
    normalize_imitation: bool = MISSING


@dataclass
class NetArch:
    pi: list[int] = MISSING
    vf: list[int] = MISSING


@dataclass
class PolicyKwargs:
    net_arch: NetArch = MISSING
    activation_fn: str = MISSING  # relu | tanh | elu
    log_std_init: float = MISSING


@dataclass
class PPOConfig:
    """stable-baselines3 PPO keyword arguments, verbatim names."""

    name: str = MISSING
    n_steps: int = MISSING
    batch_size: int = MISSING
    n_epochs: int = MISSING
    learning_rate: float = MISSING
    gamma: float = MISSING
    gae_lambda: float = MISSING
    clip_range: float = MISSING
    ent_coef: float = MISSING
    vf_coef: float = MISSING
    max_grad_norm: float = MISSING
    target_kl: Optional[float] = None  # SB3's early stop of an update's epochs; None: off (the paper)
    desired_kl: Optional[float] = None  # None: constant learning_rate (the paper)
    learning_rate_half_life: Optional[int] = None  # samples; None: constant learning_rate (the paper)
    normalize_observations: bool = False  # running mean/std inside the policy (gaitlab.normalization)
    std_half_life: Optional[int] = None  # samples: the action std's ceiling halves every this many; None: no ceiling
    std_floor: Optional[float] = None  # the action std never falls below this; None: no floor (the paper)
    # [start, end] samples: training episodes follow the paper's style until start, then a style that
    # moves linearly to the asked one by end (gaitlab.curriculum); None: the asked style throughout (the paper)
    style_curriculum: Optional[list[int]] = None
    policy_kwargs: PolicyKwargs = MISSING


@dataclass
class SimConfig:
    name: str = MISSING
    timestep: float = MISSING  # s
    control_period: float = MISSING  # s
    integrator: Optional[str] = None  # None keeps the model's
    solver: Optional[str] = None
    iterations: Optional[int] = None
    ls_iterations: Optional[int] = None

    @property
    def substeps(self) -> int:
        """Physics steps per action."""
        return round(self.control_period / self.timestep)


FOOT_HEIGHT_POINTS = ("origin", "sole")  # the values of RobotConfig.foot_height_at


@dataclass
class RobotConfig:
    """A biped as data (conf/robot/<name>.yaml): its model, what the policy drives and observes, its
    standing pose and its scale. Lists per motor or joint are in the order of `motors` and
    `observed_joints`; pairs are [left, right]."""

    name: str = MISSING
    mjcf: Optional[str] = None  # None = MuJoCo Menagerie
    menagerie_model: str = MISSING
    menagerie_entry: str = MISSING
    base_body: str = MISSING  # the floating base, the paper's pelvis
    feet: list[str] = MISSING  # foot bodies [left, right]
    foot_height_offset: float = MISSING  # m, subtracted from the height `foot_height_at` measures
    # "origin": h_foot is the foot body's origin z (the paper's, for Cassie); "sole": the lowest point of
    # the foot's colliding boxes, capsules, spheres and cylinders, so that a foot pitched toe down in swing
    # (the toe scuffing the ground while the origin is high) is as low as its toe
    foot_height_at: str = "origin"
    # samples [start, end] over which training's h_foot moves linearly from the foot origin (less its height
    # over the sole at `home`) to the sole: a long flat foot lifts its origin by pitching long before its
    # whole sole leaves the ground. Evaluations measure at the sole. None: the sole throughout
    foot_height_ramp: Optional[list[int]] = None
    motors: list[str] = MISSING  # the actuators the policy drives, in action order
    kp: list[float] = MISSING  # per motor, N m / rad (joint side)
    kd: list[float] = MISSING  # per motor, N m s / rad
    nominal_targets: list[float] = MISSING  # per motor, rad: PD target = this + action
    torque_limits: Optional[list[float]] = None  # per motor, N m; None: the model's (ctrlrange of a motor, else the joint's)
    action_limit: float = MISSING  # rad, |action| bound
    # Every other actuator of the model (a humanoid's arms and waist) holds its joint at the standing
    # pose with this PD law, N m / rad and N m s / rad; Cassie and the Berkeley Humanoid have none.
    held_kp: float = 0.0
    held_kd: float = 0.0
    observed_joints: list[str] = MISSING  # joint positions and velocities in the observation, in order
    spring_joints: list[str] = field(default_factory=list)  # r_R (eq. 7) keeps these near 0 (Cassie's shins); [] none
    hip_pitch_joints: list[str] = MISSING  # [left, right], spread by task.stepping_pose
    home_base: list[float] = MISSING  # the base's [x, y, z, qw, qx, qy, qz] at reset
    home_joints: dict[str, list[float]] = MISSING  # joint name -> qpos at reset (a ball joint's quaternion); others: the model's
    min_base_height: float = MISSING  # m, termination (eq. 8)
    max_base_height: float = MISSING  # m, termination (eq. 8)
    nominal_base_height: float = MISSING  # m, z of the commanded path (eq. 9)
    # This robot's hip-pitch height over Cassie's 0.916 m: a style option's clearance (conf/style) is
    # multiplied by it, its period and a command option's speeds by its square root (Froude similarity)
    leg_scale: float = 1.0


@dataclass
class DynamicsConfig:
    """Domain randomization (conf/dynamics, gaitlab.envs.dynamics): each range [low, high] is drawn
    uniformly per episode from the env's seeded RNG; None leaves that quantity nominal. The defaults
    are the nominal model, also for configs saved before this group existed."""

    name: str = "nominal"
    friction: Optional[list[float]] = None  # every geom's sliding friction
    mass_scale: Optional[list[float]] = None  # every body's mass and inertia, times
    payload: Optional[list[float]] = None  # kg added to the base body
    com_offset: Optional[float] = None  # m: the base body's centre of mass moved by U(-x, x) per axis
    damping_scale: Optional[list[float]] = None  # every joint's damping, times
    gain_scale: Optional[list[float]] = None  # the PD law's kp and kd (of all motors at once), times
    encoder_offset: Optional[float] = None  # rad: each observed joint's position read off by U(-x, x)
    latency: Optional[list[int]] = None  # physics substeps [fewest, most] before new PD targets act
    observation_noise: float = 0.0  # uniform noise per observation channel, times legged_gym's level
    push_interval: Optional[list[float]] = None  # s between pushes
    push_velocity: Optional[list[float]] = None  # m/s: a push changes the pelvis's horizontal velocity by this
    push_force: Optional[list[float]] = None  # N: ... or holds a horizontal pelvis force this large
    push_duration: float = 0.2  # s that a push force is held
    push_recovery: Optional[float] = None  # s after a push's start that the commanded path follows the pelvis
    # samples [start, end]: every draw is nominal until start, then goes linearly further toward the
    # ranges above, reaching them at end (each value nominal + strength x (drawn - nominal)); None: from the start
    ramp: Optional[list[int]] = None

    @property
    def changes_model(self) -> bool:
        """Whether episodes draw model parameters, so that each env needs its own copy of the model."""
        return any(getattr(self, key) is not None
                   for key in ("friction", "mass_scale", "payload", "com_offset", "damping_scale", "gain_scale"))

    @property
    def is_nominal(self) -> bool:
        """Whether nothing is drawn and nothing pushes: the env is the paper's, draw for draw."""
        return (not self.changes_model and self.encoder_offset is None and self.latency is None
                and not self.observation_noise and self.push_interval is None)


@dataclass
class TaskConfig:
    episode_steps: int = MISSING
    tracking_radius: float = MISSING  # m
    truncate_target: bool = MISSING
    penalize_vertical_velocity: bool = MISSING
    resample_every: Optional[int] = None  # control steps between new draws of the ranged style and command; None: once per episode
    stepping_pose: float = 0.0  # rad of hip pitch each leg is spread at reset, the next swing foot behind; 0: standing
    max_velocity_scale: Optional[float] = None  # m/s: ceiling on eq. 5's velocity scale; None: none, the paper's
    observe_path_offset: bool = False  # also observe the commanded path's x-y offset from the pelvis (m); False: the paper's
    # also observe the last action (the PD target offsets it set, rad, one per motor): with dynamics.latency
    # the targets in effect lag the policy's; False: the paper's
    observe_last_action: bool = False


@dataclass
class TrainConfig:
    total_timesteps: int = MISSING
    seed: int = MISSING
    n_envs: int = MISSING
    threads: Optional[int] = None  # None = all cores
    torch_threads: Optional[int] = None  # PPO update; None = all cores
    checkpoint_every: int = MISSING  # samples
    # Defaults for configs saved before these keys existed: those runs had no evaluations during training.
    eval_every: int = 0  # samples between evaluations during training; 0 = none
    eval_episodes_during: int = 5
    stop_after_in_style: Optional[int] = None  # stop once this many evaluations in a row walked in style
    eval_episodes: int = MISSING
    device: str = MISSING
    tensorboard: bool = False  # also log to RUN/tensorboard with SB3's writer (needs the tensorboard package)


@dataclass
class RunConfig:
    name: Optional[str] = None
    root: str = MISSING


@dataclass
class Config:
    style: StyleConfig = field(default_factory=StyleConfig)
    command: CommandConfig = field(default_factory=CommandConfig)
    ablation: AblationConfig = field(default_factory=AblationConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    dynamics: DynamicsConfig = field(default_factory=DynamicsConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    run: RunConfig = field(default_factory=RunConfig)
