"""Study definitions: sweeps/<kind>/<name>.yaml, expanded into one training job per variant and seed.

A study file is declarative (docs/studies.md)::

    description: "Fig. 11: is normalizing the imitation reward (eq. 3) needed?"
    overrides: [command=forward]     # optional, for every variant
    seeds: 2                         # optional: a count (seeds 0..N-1) or a list; default 1
    variants:
      none: [ablation=none]
      unnormalized: [ablation=unnormalized]

Expansion is seeds x variants, seed-major, so that a study stopped half-way already holds every
variant at the first seeds.
"""

from __future__ import annotations

import copy
import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import yaml

from gaitlab import config as config_module
from gaitlab.config import override_key, studies_dir
from gaitlab.errors import ConfigError
from gaitlab.rules import validate
from gaitlab.schema import GROUPS, Config

STUDY_KEYS = ("description", "overrides", "seeds", "variants")
VARIANT_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")  # becomes part of a folder name
# Keys a study sets itself; an override of them would be silently replaced.
SET_BY_STUDY = {"train.seed": "choose seeds with seeds=N", "run.name": "runs are named <variant>-seed<k>"}


@dataclass(frozen=True)
class Study:
    """One comparison of the paper: named variants (lists of Hydra overrides) and seeds."""

    kind: str
    name: str
    description: str
    variants: dict[str, tuple[str, ...]]
    overrides: tuple[str, ...] = ()
    seeds: tuple[int, ...] = (0,)

    @property
    def spec(self) -> str:
        """How the command line names it: KIND=NAME."""
        return f"{self.kind}={self.name}"


@dataclass(frozen=True)
class Job:
    """One training run of a study: `overrides` compose its config (gaitlab.config.compose)."""

    name: str  # the run folder's name: <variant>-seed<k>
    variant: str
    seed: int
    overrides: tuple[str, ...]

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "variant": self.variant, "seed": self.seed, "overrides": list(self.overrides)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Job":
        return cls(str(data["name"]), str(data["variant"]), int(data["seed"]), tuple(data["overrides"]))


@dataclass(frozen=True)
class Request:
    """A `gaitlab sweep` command line, split into the study, overrides and study-level arguments."""

    study: str  # KIND=NAME
    overrides: tuple[str, ...] = ()
    seeds: Optional[int] = None  # seeds=N: seeds 0..N-1, replacing the study's
    resume: Optional[Path] = None  # resume=DIR: an existing study folder
    root: Optional[Path] = None  # run.root=DIR: where the study folder goes (default: the config's)
    reuse: tuple[Path, ...] = ()  # reuse=RUN (repeatable): finished runs to import as the jobs they equal


def available_studies() -> list[str]:
    """KIND=NAME of every study file."""
    return sorted(f"{path.parent.name}={path.stem}" for path in studies_dir().glob("*/*.yaml"))


def parse_request(args: list[str] | tuple[str, ...]) -> Request:
    """Splits `KIND=NAME [OVERRIDES] [seeds=N] [resume=DIR] [reuse=RUN ...]` (the first argument always names the study).

    run.root=DIR places the study folder rather than each run, so it is not one of the jobs' overrides.
    """
    if not args:
        raise ConfigError(f"name a study as KIND=NAME; available: {', '.join(available_studies())}")
    study, *rest = args
    study_level = {"seeds": [], "resume": [], "run.root": [], "reuse": []}
    overrides = []
    for arg in rest:
        key, _, value = arg.partition("=")
        if key in study_level:
            study_level[key].append(value)
        else:
            overrides.append(arg)
    for key, values in study_level.items():
        if len(values) > 1 and key != "reuse":
            raise ConfigError(f"{key}= given more than once")
    seeds = _positive_int("seeds", study_level["seeds"][0]) if study_level["seeds"] else None
    resume, root = (Path(study_level[key][0]) if study_level[key] else None for key in ("resume", "run.root"))
    return Request(study, tuple(overrides), seeds, resume, root, tuple(Path(path) for path in study_level["reuse"]))


def load_study(spec: str) -> Study:
    """The study named KIND=NAME, from sweeps/KIND/NAME.yaml.

    Raises:
        ConfigError: an unknown study (listing the available ones) or a malformed file.
    """
    kind, _, name = spec.partition("=")
    path = studies_dir() / kind / f"{name}.yaml"
    if not name or "/" in spec or not path.is_file():
        raise ConfigError(f"{spec}: unknown study; available: {', '.join(available_studies())}")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        raise ConfigError(f"{path}: not valid YAML ({str(error).splitlines()[0]})") from None
    return _study_from_data(kind, name, data, where=f"sweeps/{kind}/{name}.yaml")


def expand(study: Study, overrides: tuple[str, ...] = (), seeds: Optional[int] = None) -> list[Job]:
    """Seeds x variants -> jobs; `overrides` (the command line's) apply to every job, after the study's.

    Raises:
        ConfigError: an override of a key that the study varies or that the study sets itself.
    """
    _check_overrides(study, overrides)
    chosen_seeds = tuple(range(seeds)) if seeds is not None else study.seeds
    return [
        Job(f"{variant}-seed{seed}", variant, seed, (*study.overrides, *variant_overrides, *overrides, f"train.seed={seed}"))
        for seed in chosen_seeds
        for variant, variant_overrides in study.variants.items()
    ]


def compose_jobs(jobs: list[Job]) -> dict[str, Config]:
    """Every job's validated config, by job name: a bad override fails here, before anything runs.

    Hydra composes once per variant; each seed's job is then a copy of it with its `train.seed`, validated
    (a copy keeps the jobs' configs independent).
    """
    configs: dict[str, Config] = {}
    by_variant: dict[str, Config] = {}
    for job in jobs:
        if job.variant not in by_variant:
            by_variant[job.variant] = config_module.compose(job.overrides)
            _check_distinct(by_variant, job.variant)
        cfg = copy.deepcopy(by_variant[job.variant])
        configs[job.name] = dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, seed=job.seed))
        validate(configs[job.name])
    return configs


# --- internals ----------------------------------------------------------------------------------


def _study_from_data(kind: str, name: str, data: Any, where: str) -> Study:
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: a study is a mapping with keys {', '.join(STUDY_KEYS)}")
    unknown = sorted(set(data) - set(STUDY_KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r}; a study has: {', '.join(STUDY_KEYS)}")
    variants = data.get("variants")
    if not isinstance(variants, dict) or not variants:
        raise ConfigError(f"{where}: 'variants' must map each variant's name to a list of overrides")
    for variant in variants:
        if not VARIANT_NAME.match(str(variant)):
            raise ConfigError(f"{where}: variant name {variant!r} may hold only letters, digits, '_', '.', '-'")
    return Study(
        kind=kind,
        name=name,
        description=str(data.get("description", "")),
        variants={str(v): _override_list(o, f"{where}: variants.{v}") for v, o in variants.items()},
        overrides=_override_list(data.get("overrides", []), f"{where}: overrides"),
        seeds=_seeds(data.get("seeds", 1), where),
    )


def _override_list(value: Any, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(item, str) and "=" in item for item in value):
        raise ConfigError(f"{where} must be a list of key=value overrides, e.g. [ablation=none]")
    return tuple(value)


def _seeds(value: Any, where: str) -> tuple[int, ...]:
    if isinstance(value, int) and not isinstance(value, bool) and value > 0:
        return tuple(range(value))
    if (isinstance(value, list) and value and all(isinstance(s, int) and not isinstance(s, bool) for s in value)
            and len(set(value)) == len(value)):
        return tuple(value)
    raise ConfigError(f"{where}: 'seeds' must be a positive count or a list of distinct integers")


def _check_overrides(study: Study, overrides: tuple[str, ...]) -> None:
    varied = {override_key(o) for variant in study.variants.values() for o in variant}
    for override in overrides:
        key = override_key(override)
        if key in varied:
            raise ConfigError(f"{override}: study {study.spec} varies {key} itself; "
                              f"pick another study or train the run alone with gaitlab train")
        if key in SET_BY_STUDY:
            raise ConfigError(f"{override}: the study sets {key} itself ({SET_BY_STUDY[key]})")


def _check_distinct(by_variant: dict[str, Config], variant: str) -> None:
    """Refuses a variant that is the same experiment as an earlier one (an override of the key that
    tells them apart, e.g. style.clearance in a study of style options): a study's variants differ."""
    labels = {f"{group}.name" for group in GROUPS}  # an option's name is a label, not the experiment

    def experiment(cfg: Config) -> dict:
        return {k: v for k, v in config_module.experiment(cfg, seed=False).items() if k not in labels}

    for other, cfg in by_variant.items():
        if other != variant and experiment(cfg) == experiment(by_variant[variant]):
            raise ConfigError(f"variants {other} and {variant} would be the same experiment with these overrides "
                              "(one sets what tells them apart); drop it, or train the run alone with gaitlab train")


def _positive_int(key: str, value: str) -> int:
    if not value.isdigit() or int(value) < 1:
        raise ConfigError(f"{key}={value}: must be a positive integer")
    return int(value)
