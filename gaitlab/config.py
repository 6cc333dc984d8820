"""Configuration: Hydra composes conf/ with a user's overrides into a checked, typed `Config`.

The YAML files in conf/ hold every value and gaitlab.schema their types; this module composes
them, checks what the types cannot (`RULES`), and reads and writes a run's config.yaml.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import os
import re
import sys
import typing
from importlib import resources
from pathlib import Path
from typing import Any, Iterator

from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from gaitlab.errors import ConfigError, first_line
from gaitlab.rules import LEG_SCALE_ALLOWED, is_number, validate
from gaitlab.schema import COMMAND_KEYS, GROUPS, STYLE_KEYS, Config, StyleConfig, bounds, is_range

# Keys that change how long or how a run is computed, not what it learns: a resume may change them,
# and runs that differ only in them (and the seed) are repeats of one experiment.
EXPERIMENT_NEUTRAL_KEYS = (
    "train.total_timesteps", "train.stop_after_in_style", "train.threads", "train.torch_threads", "train.device",
    "train.checkpoint_every", "train.eval_every", "train.eval_episodes_during", "train.eval_episodes",
    "train.tensorboard",
)


# Keys that were renamed: an override of the old name is refused with the new one, and a run's
# config.yaml that holds the old name is read as the new.
RENAMED_KEYS = {
    "train.stop_after_walking": ("train.stop_after_in_style", "it counts the evaluations in a row that walk in style"),
    **{f"task.{old}_pelvis_height": (f"robot.{old}_base_height", "each robot has its own heights")
       for old in ("min", "max", "nominal")},
}
# What a robot section saved before robots were data (conf/robot) lacked: it was Cassie's, with its gains
# and targets given once per leg for both legs.
PER_LEG_KEYS = ("kp", "kd", "nominal_targets")


# Keys of which at most one may be set (not null): an override that sets one sets the others to null,
# unless it sets them too, so `ppo.desired_kl=0.01` on the recipe replaces its halving rate, and
# `dynamics.push_force=[50,100]` on dynamics=randomized its kicks.
EXCLUSIVE_KEYS = (("ppo.desired_kl", "ppo.learning_rate_half_life"), ("dynamics.push_velocity", "dynamics.push_force"))


def _exclusive(overrides: list[str]) -> list[str]:
    """`overrides` with the other keys of EXCLUSIVE_KEYS set to null where one of them is set, noted on stderr."""
    given = {override_key(o): o.split("=", 1)[1] for o in overrides if "=" in o}
    added = []
    for keys in EXCLUSIVE_KEYS:
        set_now = [key for key in keys if key in given and given[key].strip().lower() not in ("null", "none", "~")]
        nulled = [f"{key}=null" for key in keys if key not in given] if set_now else []
        if nulled:
            print(f"gaitlab: note: {set_now[0]}={given[set_now[0]]} sets {' '.join(nulled)} (at most one of "
                  f"{', '.join(keys)} is set)", file=sys.stderr)
        added += nulled
    return [*overrides, *added]


def config_dir() -> Path:
    """The folder holding config.yaml and one subfolder per group."""
    return Path(str(resources.files("gaitlab.conf")))


def studies_dir() -> Path:
    """The folder holding one subfolder of study files per kind (sweeps/, ships as gaitlab.sweeps)."""
    return Path(str(resources.files("gaitlab.sweeps")))


def group_options(group: str) -> list[str]:
    """Option names of a config group (the YAML file stems)."""
    return sorted(p.stem for p in (config_dir() / group).glob("*.yaml"))


def default_options() -> dict[str, str]:
    """Each config group's default option, from conf/config.yaml's defaults list (without composing)."""
    import yaml

    entries = yaml.safe_load((config_dir() / "config.yaml").read_text())["defaults"]
    return {group: option for entry in entries if isinstance(entry, dict) for group, option in entry.items()}


def compose(overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Composes conf/ with Hydra overrides and returns the validated, typed config.

    A style or command option (conf/style, conf/command) is Cassie's; on another robot its values are
    scaled to that robot's legs (`scale_to_robot`). A value given as a key (``style.clearance=0.07``)
    is taken as it is, in metres, seconds and m/s.

    Args:
        overrides: Hydra override strings, e.g. ``["style=clearance_0.20", "command.vx=0.3"]``.

    Raises:
        ConfigError: one line naming the bad key or value and what is allowed.
    """
    return copy.deepcopy(_composed(tuple(overrides)))


@functools.lru_cache(maxsize=256)
def _composed(overrides: tuple[str, ...]) -> Config:
    """`compose`, once per set of overrides in a process: Hydra takes about 0.2 s a call, and conf/ does
    not change while a process runs (plots and studies compose the same options many times)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException

    overrides = list(overrides)
    for override in overrides:
        _check_override(override)
    overrides = _exclusive(overrides)
    as_given = [o for o in overrides if override_key(o).split(".")[0] in ("style", "command") and "." in override_key(o)]
    try:
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            raw = hydra_compose(config_name="config", overrides=[o for o in overrides if o not in as_given])
    except (HydraException, OmegaConfBaseException) as error:
        raise ConfigError(first_line(error)) from None
    data = OmegaConf.to_container(raw, resolve=True)
    scale_to_robot(data, data["robot"].get("leg_scale", 1.0))
    return from_container(data, as_given)


def _check_style_name(style: StyleConfig, leg_scale: float) -> None:
    """Refuses a style named after an option of conf/style whose values it does not have (a run, its plots
    and studies would label it as that option)."""
    if style.name not in group_options("style"):
        return
    option = style_option(style.name, leg_scale)
    for key in (*STYLE_KEYS, "observed"):
        if getattr(style, key) != getattr(option, key):
            raise ConfigError(f"style.name={style.name}: the name of the option style={style.name}, whose {key} is "
                              f"{getattr(option, key)}, not {getattr(style, key)}; give this style a name of its own")


# A style's clearance is a length; its period and a command's speeds go with the square root of one
# (Froude similarity: T ~ sqrt(L/g), v ~ sqrt(g L)).
LEG_SCALE_POWERS = {("style", "clearance"): 1.0, ("style", "period"): 0.5, ("command", "vx"): 0.5, ("command", "vy"): 0.5}


def scale_to_robot(data: dict[str, Any], leg_scale: float) -> None:
    """Scales the style and command sections that `data` holds (Cassie's, from their options) in place to
    a robot's `leg_scale`: its hip-pitch height over Cassie's. Cassie's (1.0) changes nothing."""
    if not (is_number(leg_scale) and leg_scale > 0):  # before it scales anything, in place of a type error
        raise ConfigError(f"robot.leg_scale={leg_scale}: {LEG_SCALE_ALLOWED}")
    if leg_scale == 1.0:
        return
    for (section, key), power in LEG_SCALE_POWERS.items():
        if key in data.get(section, {}):  # rounded to 0.1 mm, ms and mm/s: a config.yaml that reads as it was meant
            value, factor = data[section][key], leg_scale ** power
            data[section][key] = [round(v * factor, 4) for v in value] if isinstance(value, list) else round(value * factor, 4)


CURRICULUM_FIRST_STYLE = "paper"  # the style option a style curriculum starts from: the one the recipe walks in


def style_option(name: str, leg_scale: float = 1.0) -> StyleConfig:
    """The style of the option conf/style/<name>.yaml, scaled to a robot's `leg_scale` (`scale_to_robot`)."""
    return compose([f"style={name}", f"robot.leg_scale={leg_scale!r}"]).style


def curriculum_moves_nothing(cfg: Config) -> bool:
    """Whether `ppo.style_curriculum` changes nothing for `cfg`: every fixed style value is already the
    curriculum's first style's (the paper's style at the robot's scale, or a range that each episode
    draws from)."""
    first = style_option(CURRICULUM_FIRST_STYLE, cfg.robot.leg_scale)
    return all(is_range(getattr(cfg.style, key)) or getattr(cfg.style, key) == getattr(first, key) for key in STYLE_KEYS)


def override_key(override: str) -> str:
    """The key of a Hydra override: `+train.seed=3` -> `train.seed`."""
    return override.split("=", 1)[0].lstrip("+~")


def from_container(
    data: dict[str, Any], overrides: list[str] | tuple[str, ...] = (), allow_groups: bool = False,
    within_ranges: bool = False,
) -> Config:
    """Builds a validated Config from plain data (e.g. a run's config.yaml) plus overrides.

    Args:
        data: a whole config as plain data.
        overrides: ``key=value`` overrides; with `allow_groups` also ``group=option``, which
            replaces that group's section with the option's file (e.g. ``command=lateral``).
        allow_groups: whether ``group=option`` overrides are allowed (a resumed run keeps its groups).
        within_ranges: whether a style or command value must stay inside a range that `data` holds
            there: when `data` is a conditioned run's config that a policy is evaluated at.
    """
    for override in overrides:
        _check_override(override, allow_groups=allow_groups)
    data = _renamed(data)
    overrides = _exclusive(list(overrides))
    options = [o for o in overrides if override_key(o) in GROUPS]
    values = [o for o in overrides if o not in options]
    try:
        sections = [_group_option(*o.split("=", 1)) for o in options]
        robot = next((section["robot"] for section in sections if "robot" in section), data.get("robot", {}))
        for section in sections:  # a style or command option at the robot's size, as compose gives it
            scale_to_robot(section, robot.get("leg_scale", 1.0))
        merged = OmegaConf.merge(OmegaConf.structured(Config), data, *sections, OmegaConf.from_dotlist(values))
        missing = sorted(OmegaConf.missing_keys(merged))
        if missing:
            raise ConfigError(f"incomplete: no value for {', '.join(missing[:3])}"
                              f"{f' and {len(missing) - 3} more' if len(missing) > 3 else ''} (a file cut short?)")
        cfg = OmegaConf.to_object(merged)
    except OmegaConfBaseException as error:
        raise ConfigError(_omegaconf_message(error)) from None
    _as_floats(cfg)
    validate(cfg)
    if any(override_key(o) == "style.name" for o in values):
        _check_style_name(cfg.style, cfg.robot.leg_scale)
    if within_ranges:
        _check_within_ranges(data, cfg)
    return cfg


def _renamed(data: dict[str, Any]) -> dict[str, Any]:
    """`data` with each of RENAMED_KEYS under its new name and a robot section from before robots were
    data filled in (a config.yaml saved before the change)."""
    data = copy.deepcopy(data)
    for old, (new, _) in RENAMED_KEYS.items():
        (old_section, old_key), (new_section, new_key) = old.split("."), new.split(".")
        section = data.get(old_section)
        if isinstance(section, dict) and old_key in section:
            data.setdefault(new_section, {}).setdefault(new_key, section.pop(old_key))
    robot = data.get("robot")
    if isinstance(robot, dict) and "motors" not in robot:  # after the renames: a run's own heights stay
        cassie = OmegaConf.to_container(OmegaConf.load(config_dir() / "robot" / "cassie.yaml"))
        for key in PER_LEG_KEYS:
            if isinstance(robot.get(key), list) and len(robot[key]) == len(cassie[key]) // 2:
                robot[key] = robot[key] * 2
        data["robot"] = {**cassie, **robot}
    return data


def _as_floats(cfg: Config) -> None:
    """Style and command numbers as floats (the schema types them Any): `1` and `1.0` are one value."""
    for section, keys in ((cfg.style, STYLE_KEYS), (cfg.command, COMMAND_KEYS)):
        for key in keys:
            value = getattr(section, key)
            if is_range(value) and all(is_number(v) for v in value):
                setattr(section, key, [float(v) for v in value])
            elif is_number(value):
                setattr(section, key, float(value))


def _check_within_ranges(data: dict[str, Any], cfg: Config) -> None:
    """A value that replaces a range of `data` (a run's config) must lie inside it: a conditioned
    policy knows only the styles and commands it was trained on."""
    for section, keys in (("style", STYLE_KEYS), ("command", COMMAND_KEYS)):
        for key in keys:
            trained = (data.get(section) or {}).get(key)
            if not is_range(trained):
                continue
            value = getattr(getattr(cfg, section), key)
            (low, high), (asked_low, asked_high) = bounds(trained), bounds(value)
            if not low <= asked_low <= asked_high <= high:
                raise ConfigError(f"{section}.{key}={value}: outside the range the run was trained on, "
                                  f"[{low:g}, {high:g}]")


def to_container(cfg: Config) -> dict[str, Any]:
    """The config as plain data, for config.yaml."""
    return dataclasses.asdict(cfg)


def flatten(cfg: Config) -> dict[str, Any]:
    """The config as ``{"style.clearance": 0.12, ...}``, lists as tuples (so values compare and hash)."""
    def walk(data: dict[str, Any], prefix: str) -> Iterator[tuple[str, Any]]:
        for key, value in data.items():
            if isinstance(value, dict):
                yield from walk(value, f"{prefix}{key}.")
            else:
                yield f"{prefix}{key}", _frozen(value)

    return dict(walk(to_container(cfg), ""))


def differing_keys(first: dict[str, Any], second: dict[str, Any]) -> list[str]:
    """The keys of two flat configs (`flatten`, `experiment`) whose values differ, sorted."""
    return sorted(key for key in first.keys() | second.keys() if first.get(key) != second.get(key))


def changed_keys(before: Config, after: Config) -> dict[str, tuple[Any, Any]]:
    """``{key: (before, after)}`` of the keys whose values differ."""
    old, new = flatten(before), flatten(after)
    return {key: (old.get(key), new.get(key)) for key in differing_keys(old, new)}


def overrides_of(cfg: Config) -> dict[str, Any]:
    """The values in which `cfg` differs from the files of its group options (what KEY=VALUE changed)."""
    options = [f"{group}={getattr(cfg, group).name}" for group in GROUPS]
    return {key: after for key, (_, after) in changed_keys(compose(options), cfg).items()}


def experiment(cfg: Config, seed: bool = True) -> dict[str, Any]:
    """`flatten(cfg)` without what does not make another experiment: EXPERIMENT_NEUTRAL_KEYS, run.*,
    `ppo.style_curriculum` where it moves nothing (`curriculum_moves_nothing`: a run of the paper's
    style is the same experiment with it or without) and, unless `seed`, train.seed (runs that differ
    only in it are repeats)."""
    inert = {"ppo.style_curriculum"} if curriculum_moves_nothing(cfg) else set()
    return {key: value for key, value in flatten(cfg).items()
            if key not in EXPERIMENT_NEUTRAL_KEYS and key not in inert and not key.startswith("run.")
            and (seed or key != "train.seed")}


def _frozen(value: Any) -> Any:
    return tuple(_frozen(item) for item in value) if isinstance(value, list) else value


def to_yaml(cfg: Config) -> str:
    """The config as a run's config.yaml holds it."""
    return OmegaConf.to_yaml(OmegaConf.create(to_container(cfg)))


def save(cfg: Config, path: Path) -> None:
    from gaitlab.runs import write_atomic

    write_atomic(path, to_yaml(cfg))


def load(path: Path, overrides: list[str] | tuple[str, ...] = (), allow_groups: bool = False,
         within_ranges: bool = True) -> Config:
    """Reads a resolved config.yaml written by `save`, plus overrides (see `from_container`).

    By default a value that replaces one of the file's ranges must lie inside it (a conditioned
    run evaluated at one point); training that starts a new experiment from a run (a branch) and
    resume, which judges changes itself, pass ``within_ranges=False``.
    """
    import yaml

    try:
        data = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    except (OSError, OmegaConfBaseException, ValueError, yaml.YAMLError) as error:
        raise ConfigError(f"{path}: not a readable gaitlab config ({first_line(error)})") from None
    if not data:
        raise ConfigError(f"{path}: empty; not a gaitlab config")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: not a gaitlab config")
    try:
        return from_container(data, overrides, allow_groups, within_ranges)
    except ConfigError as error:
        try:  # a fault of the file itself names the file; an override's is said as it is
            from_container(data, (), allow_groups, within_ranges)
        except ConfigError as own:
            raise ConfigError(f"{path}: {own}") from None
        raise error


def _group_option(group: str, option: str) -> dict[str, Any]:
    """One group option's file as a config section, e.g. ``{"command": {...lateral.yaml...}}``; an option
    built on another (ppo=conditioned's defaults list: stable) brings that one's keys, then its own."""
    group = group.lstrip("+~")
    own = OmegaConf.to_container(OmegaConf.load(config_dir() / group / f"{option}.yaml"))
    bases = [_group_option(group, base)[group] for base in own.pop("defaults", []) if base != "_self_"]
    return {group: {key: value for section in [*bases, own] for key, value in section.items()}}


def _check_override(override: str, allow_groups: bool = True) -> None:
    """Gives unknown groups, options and keys a one-line message before Hydra sees them."""
    if "=" not in override:
        raise ConfigError(f"{override!r}: overrides look like key=value, e.g. style=clearance_0.20 or train.seed=1")
    key, value = override.split("=", 1)
    key = key.lstrip("+~")
    if key in RENAMED_KEYS:
        new, why = RENAMED_KEYS[key]
        raise ConfigError(f"{key}: renamed {new} ({why}); use {new}={value}")
    if key in GROUPS:
        if not allow_groups:
            raise ConfigError(f"{override}: a resumed run keeps its config groups; only key=value overrides apply")
        options = group_options(key)
        if value not in options:
            study = (studies_dir() / key / f"{value}.yaml").is_file()
            raise ConfigError(f"{key}={value}: unknown option; {key} has: {', '.join(options)}"
                              + (f" ({key}={value} is a study: gaitlab sweep {key}={value})" if study else ""))
        return
    schema: Any = Config
    path = key.split(".")
    for depth, part in enumerate(path):
        fields = {f.name: f for f in dataclasses.fields(schema)} if dataclasses.is_dataclass(schema) else {}
        if part not in fields:
            where = ".".join(path[:depth]) or "the config"
            known = ", ".join(fields) if fields else "no sub-keys"
            raise ConfigError(f"{key}={value}: unknown key; {where} has: {known}")
        schema = typing.get_type_hints(schema)[part]  # resolves the string annotations of `from __future__`


CONVERSIONS = {"Integer": "must be an integer", "Float": "must be a number", "bool": "must be true or false"}


def _omegaconf_message(error: OmegaConfBaseException) -> str:
    key = getattr(error, "full_key", None)
    message = getattr(error, "msg", None) or first_line(error)
    message = message.splitlines()[0]
    converted = (re.fullmatch(r"Value '(.*)' of type '\w+' could not be converted to (\w+)", message)
                 or re.fullmatch(r"Value '(.*)' is not a valid (bool) \(type \w+\)", message))
    if key and "is not a ListConfig" in message:  # a number or a word where a list belongs
        return f"{key}: must be a list, written [a, b, ...]"
    if key and re.fullmatch(r"Incompatible value 'None' for field of type '\w+'", message):  # null for a value
        return f"{key}=null: must be given (this key has no null)"
    if key and converted and converted[2] in CONVERSIONS:  # "train.seed=1.5: must be an integer", as RULES say it
        value, allowed = converted[1], CONVERSIONS[converted[2]]
        whole = re.fullmatch(r"(-?\d+)\.0", value) if converted[2] == "Integer" else None
        return f"{key}={value}: {allowed}" + (f" (write {whole[1]})" if whole else "")
    return f"{key}: {message}" if key else message


def default_threads() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # macOS
        return os.cpu_count() or 1
