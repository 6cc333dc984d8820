"""What the config's types cannot check (`RULES`), one rule per line, and `validate`, which applies
them: each broken rule is one line, "key=value: what is allowed"."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable

from gaitlab.errors import ConfigError
from gaitlab.schema import COMMAND_KEYS, FOOT_HEIGHT_POINTS, STYLE_KEYS, Config, bounds, is_range


def _positive(value: Any, cfg: "Config") -> bool:
    return value > 0


def _positive_or_null(value: Any, cfg: "Config") -> bool:
    return value is None or value > 0


ACTIVATIONS = {"relu": "ReLU", "tanh": "Tanh", "elu": "ELU"}  # ppo.policy_kwargs.activation_fn -> torch.nn's


def _samples_span(value: Any, cfg: Config) -> bool:
    return value is None or (len(value) == 2 and 0 <= value[0] < value[1])


def _a_span_or(otherwise: str) -> str:
    return f"must be [start, end], samples with 0 <= start < end, or null to {otherwise}"


def trained_samples(cfg: Config, start: int = 0) -> int:
    """Where a run from `start` samples stops: train.total_timesteps, rounded up to whole rollouts
    (ppo.n_steps x train.n_envs), as SB3 learns them."""
    rollout, left = cfg.ppo.n_steps * cfg.train.n_envs, cfg.train.total_timesteps - start
    return start + max(0, -(-left // rollout)) * rollout


# Ramps that training must complete, and what it would otherwise never meet.
RAMPS_TO_COMPLETE = {"robot.foot_height_ramp": "the sole", "dynamics.ramp": "the full ranges"}


def check_ramps_end(cfg: Config, start: int = 0) -> None:
    """Each of RAMPS_TO_COMPLETE must end by the start of the last rollout of a training from `start`
    samples (a resume goes on in whole rollouts from its checkpoint), the last moment the training
    envs follow the samples (gaitlab.callbacks.FollowSamples)."""
    rollout = cfg.ppo.n_steps * cfg.train.n_envs
    last = trained_samples(cfg, start) - rollout
    for key, what in RAMPS_TO_COMPLETE.items():
        span = _value_at(cfg, key)
        if span is None or span[1] <= last:
            continue
        whole = start + (-(-(span[1] - start) // rollout) + 1) * rollout  # the smallest budget that completes it
        since = f" from the checkpoint at {start}" if start else ""
        raise ConfigError(f"{key}={list(span)}: must end by {last} samples, where the last rollout of "
                          f"train.total_timesteps={cfg.train.total_timesteps}{since} starts, or training never "
                          f"meets {what}; end it sooner or give train.total_timesteps={whole}")


def _one_per_motor(value: Any, cfg: "Config") -> bool:
    return value is None or len(value) == len(cfg.robot.motors)


def _a_pair(value: Any, cfg: "Config") -> bool:
    return len(value) == 2


CASSIE_HIP_HEIGHT = 0.916  # m, Cassie's hip-pitch joints over the floor in Menagerie's standing keyframe


def hip_height(cfg: "Config") -> float:
    """The robot's hip-pitch height (m), by the definition of `robot.leg_scale`."""
    return cfg.robot.leg_scale * CASSIE_HIP_HEIGHT


# m/s: Cassie's fastest, its 100 m run in 24.73 s (Guinness World Records, 2022); on another robot times
# sqrt(robot.leg_scale), as its commands are scaled (gaitlab.config.scale_to_robot).
CASSIE_TOP_SPEED = 4.0


def top_speed(cfg: "Config") -> float:
    """The fastest command (m/s) a robot of `robot.leg_scale` is asked for: Cassie's top speed, scaled."""
    return CASSIE_TOP_SPEED * math.sqrt(cfg.robot.leg_scale)


def _under_top_speed(value: Any, cfg: "Config") -> bool:
    return max(abs(v) for v in bounds(value)) <= top_speed(cfg)


LEG_SCALE_ALLOWED = "must be a number > 0 (the robot's hip-pitch height over Cassie's)"

# What the schema's types cannot check, one rule per line: (key, check(value, cfg), what is allowed:
# a text, or a function of the config giving it). A broken rule is one line: "key=value: allowed".
# The rollout's sizes come first: later rules divide by them.
RULES: tuple[tuple[str, Callable[[Any, "Config"], bool], "str | Callable[[Config], str]"], ...] = (
    *((f"train.{key}", _positive, "must be a positive integer") for key in ("total_timesteps", "n_envs", "checkpoint_every")),
    *((f"ppo.{key}", _positive, "must be a positive integer") for key in ("n_steps", "batch_size", "n_epochs")),
    ("robot.leg_scale", _positive, LEG_SCALE_ALLOWED),
    *((f"robot.{key}", _one_per_motor, lambda cfg: f"needs one number per motor ({len(cfg.robot.motors)}: robot.motors)")
      for key in ("kp", "kd", "nominal_targets", "torque_limits")),
    *((f"robot.{key}", lambda value, cfg: value is None or all(v >= 0 for v in value), "must be >= 0 for every motor")
      for key in ("kp", "kd")),
    ("robot.torque_limits", lambda value, cfg: value is None or all(v > 0 for v in value),
     "must be > 0 for every motor (N m), or null for the motors' ctrlrange"),
    *((f"robot.{key}", lambda value, cfg: value >= 0, "must be >= 0") for key in ("held_kp", "held_kd")),
    ("robot.foot_height_at", lambda value, cfg: value in FOOT_HEIGHT_POINTS, f"must be one of {', '.join(FOOT_HEIGHT_POINTS)}"),
    # A sole rests within 3 mm of the ground on every robot here; an origin's offset (0.03-0.07 m)
    # left on a sole would read every foot as that far below the ground.
    ("robot.foot_height_offset", lambda value, cfg: cfg.robot.foot_height_at != "sole" or abs(value) <= 0.01,
     "must be within 0.01 m of 0 with robot.foot_height_at=sole (the sole's own resting height): give "
     "robot.foot_height_offset=0 with it"),
    ("robot.foot_height_ramp", _samples_span, _a_span_or("imitate at the sole throughout")),
    ("robot.foot_height_ramp", lambda value, cfg: value is None or cfg.robot.foot_height_at == "sole",
     "moves the imitated foot height from the origin to the sole: give robot.foot_height_at=sole (or null)"),
    ("robot.action_limit", _positive, "must be > 0 (rad: the largest PD target offset an action gives)"),
    *((f"robot.{key}", _a_pair, "needs two names, [left, right]") for key in ("feet", "hip_pitch_joints")),
    ("robot.home_base", lambda value, cfg: len(value) == 7, "needs 7 numbers: [x, y, z, qw, qx, qy, qz]"),
    ("robot.min_base_height", lambda value, cfg: 0 <= value < cfg.robot.max_base_height, "must be >= 0 and below robot.max_base_height"),
    ("robot.nominal_base_height", lambda value, cfg: cfg.robot.min_base_height < value < cfg.robot.max_base_height,
     "must be between robot.min_base_height and robot.max_base_height (the commanded path's height)"),
    ("style.clearance", lambda value, cfg: bounds(value)[0] > 0, "must be > 0 (m)"),
    ("style.clearance", lambda value, cfg: bounds(value)[1] < hip_height(cfg),
     lambda cfg: f"must be below the robot's hip ({hip_height(cfg):.3g} m: robot.leg_scale x Cassie's "
                 f"{CASSIE_HIP_HEIGHT} m): a swinging foot cannot rise above it"),
    ("style.double_support_ratio", lambda value, cfg: 0 <= bounds(value)[0] and bounds(value)[1] < 1,
     "must be in [0, 1): dh must stay below h"),
    *((f"command.{key}", _under_top_speed,
       lambda cfg: f"must be within +-{top_speed(cfg):.3g} m/s (Cassie's top speed of {CASSIE_TOP_SPEED:g} m/s, "
                   "times sqrt(robot.leg_scale))") for key in COMMAND_KEYS),
    ("sim.timestep", _positive, "must be > 0 (s)"),
    ("sim.control_period", lambda value, cfg: value >= cfg.sim.timestep, "must be >= sim.timestep"),
    ("sim.control_period", lambda value, cfg: math.isclose(cfg.sim.substeps * cfg.sim.timestep, value, rel_tol=1e-6),
     lambda cfg: f"must be a whole number of sim.timestep={cfg.sim.timestep}"),
    ("style.period", lambda value, cfg: bounds(value)[0] >= 2 * cfg.sim.control_period,
     lambda cfg: f"must be > 0 and at least two control steps ({2 * cfg.sim.control_period:g} s)"),
    ("task.resample_every", _positive_or_null,
     "must be a positive number of control steps, or null for once per episode"),
    ("task.stepping_pose", lambda value, cfg: 0 <= value <= 0.4, "must be in [0, 0.4] rad of hip pitch (0: the standing pose)"),
    ("task.max_velocity_scale", _positive_or_null, "must be a positive speed in m/s, or null for the paper's scale"),
    ("task.episode_steps", _positive, "must be a positive integer"),
    ("train.seed", lambda value, cfg: 0 <= value < 2**32, "must be an integer in [0, 2**32 - 1]"),
    ("train.eval_episodes", lambda value, cfg: value >= 0, "must be >= 0"),
    ("train.eval_every", lambda value, cfg: value >= 0, "must be >= 0 (0 = no evaluations)"),
    ("train.eval_episodes_during", _positive, "must be a positive integer"),
    ("train.stop_after_in_style", _positive_or_null, "must be a positive integer, or null to train to train.total_timesteps"),
    ("train.stop_after_in_style", lambda value, cfg: not value or cfg.train.eval_every > 0,
     "needs evaluations during training (train.eval_every > 0)"),
    *((f"train.{key}", _positive_or_null, "must be a positive integer or null (all cores)") for key in ("threads", "torch_threads")),
    ("ppo.learning_rate", _positive, "must be > 0"),
    ("ppo.gamma", lambda value, cfg: 0 < value <= 1, "must be in (0, 1] (the discount per control step)"),
    ("ppo.gae_lambda", lambda value, cfg: 0 <= value <= 1, "must be in [0, 1]"),
    ("ppo.clip_range", _positive, "must be > 0"),
    ("ppo.vf_coef", lambda value, cfg: value >= 0, "must be >= 0"),
    ("ppo.max_grad_norm", _positive, "must be > 0"),
    ("ppo.desired_kl", _positive_or_null, "must be > 0, or null for the paper's constant learning rate"),
    ("ppo.learning_rate_half_life", _positive_or_null, "must be a positive number of samples, or null for a constant rate"),
    ("ppo.std_half_life", _positive_or_null, "must be a positive number of samples, or null for no ceiling"),
    ("ppo.std_floor", _positive_or_null, "must be > 0, or null for no floor"),
    ("ppo.style_curriculum", _samples_span, _a_span_or("train on the asked style throughout")),
    ("dynamics.ramp", _samples_span, _a_span_or("draw from the full ranges throughout")),
    ("dynamics.ramp", lambda value, cfg: value is None or not cfg.dynamics.is_nominal,
     "ramps nothing on the nominal model, which draws nothing: give dynamics=randomized (or null)"),
    ("ppo.target_kl", _positive_or_null, "must be > 0, or null for no early stop"),
    ("ppo.policy_kwargs.activation_fn", lambda value, cfg: value in ACTIVATIONS, f"must be one of: {', '.join(ACTIVATIONS)}"),
    *((f"dynamics.{key}", lambda value, cfg: value is None or (len(value) == 2 and 0 <= value[0] <= value[1]),
       "must be [low, high] with 0 <= low <= high, or null for the nominal value")
      for key in ("friction", "damping_scale", "latency", "push_interval", "push_velocity", "push_force")),
    *((f"dynamics.{key}", lambda value, cfg: value is None or (len(value) == 2 and 0 < value[0] <= value[1]),
       "must be [low, high] with 0 < low <= high, or null for the nominal value") for key in ("mass_scale", "gain_scale")),
    ("dynamics.latency", lambda value, cfg: value is None or value[1] <= cfg.sim.substeps,
     lambda cfg: f"must be at most one control step ({cfg.sim.substeps} physics substeps)"),
    ("dynamics.push_duration", _positive, "must be > 0 (s)"),
    *((f"dynamics.{key}", lambda value, cfg: value is None or cfg.dynamics.push_interval is not None,
       "needs dynamics.push_interval (how often to push)") for key in ("push_velocity", "push_force")),
    ("dynamics.payload", lambda value, cfg: value is None or (len(value) == 2 and value[0] <= value[1]),
     "must be [low, high] kg, or null for none"),
    *((f"dynamics.{key}", lambda value, cfg: value is None or value >= 0, "must be >= 0, or null for none")
      for key in ("com_offset", "encoder_offset", "push_recovery")),
    ("dynamics.observation_noise", lambda value, cfg: value >= 0, "must be >= 0 (times legged_gym's level; 0: none)"),
    ("dynamics.push_interval", lambda value, cfg: value is None or value[0] > 0, "must be > 0 s apart"),
    ("dynamics.push_interval", lambda value, cfg: value is None or cfg.dynamics.push_velocity is not None
     or cfg.dynamics.push_force is not None, "needs one of dynamics.push_velocity (kicks) and dynamics.push_force (held forces)"),
    ("dynamics.push_force", lambda value, cfg: value is None or cfg.dynamics.push_velocity is None,
     "held forces and dynamics.push_velocity (kicks) are two kinds of push: set the other to null"),
    ("robot.mjcf", lambda value, cfg: value is None or Path(value).is_file(), "must be an existing MJCF file"),
    ("run.name", lambda value, cfg: value is None or (Path(value).name == value and value not in ("", ".", "..")),
     "must be a folder name inside run.root (no / or ..), or null for one made from the config"),
)


def validate(cfg: Config) -> None:
    """Checks what the schema's types cannot (RULES): ranges, finiteness, the robot model's existence."""
    for section, keys in (("style", STYLE_KEYS), ("command", COMMAND_KEYS)):
        for key in keys:
            _check_value(f"{section}.{key}", getattr(getattr(cfg, section), key))
    for key, check, allowed in RULES:
        value = _value_at(cfg, key)
        if not check(value, cfg):  # the text only now: a function of it may need what a later rule checks
            shown = list(value) if isinstance(value, (list, tuple)) else value
            raise ConfigError(f"{key}={shown}: {allowed(cfg) if callable(allowed) else allowed}")
    check_ramps_end(cfg)
    if cfg.ppo.learning_rate_half_life and cfg.ppo.desired_kl:
        raise ConfigError(f"ppo.learning_rate_half_life={cfg.ppo.learning_rate_half_life} and ppo.desired_kl="
                          f"{cfg.ppo.desired_kl} both set the learning rate; set one of them to null")


def _value_at(cfg: Config, key: str) -> Any:
    """The value at a dotted key, e.g. ``_value_at(cfg, "ppo.policy_kwargs.activation_fn")``."""
    value: Any = cfg
    for part in key.split("."):
        value = getattr(value, part)
    return value


def _check_value(key: str, value: Any) -> None:
    """A style or command value: a finite number, or a non-empty range [low, high] of them."""
    if is_range(value):
        _require(len(value) == 2 and all(is_number(v) for v in value), key, list(value),
                 "a range is [low, high], two numbers")
        _require(value[0] < value[1], key, list(value), "an empty range: low must be below high")
    else:
        _require(is_number(value), key, value, "must be a finite number, or a range [low, high]")


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _require(ok: bool, key: str, value: Any, allowed: str) -> None:
    if not ok:
        raise ConfigError(f"{key}={value}: {allowed}")
