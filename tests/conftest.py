"""Shared fixtures. Tests load Cassie from ../shared/menagerie when MENAGERIE_ROOT is unset."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

SHARED_MENAGERIE = Path(__file__).resolve().parents[1].parent / "shared" / "menagerie"
if "MENAGERIE_ROOT" not in os.environ and SHARED_MENAGERIE.is_dir():
    os.environ["MENAGERIE_ROOT"] = str(SHARED_MENAGERIE)

from gaitlab.config import compose  # noqa: E402
from tests.helpers import TINY  # noqa: E402


@pytest.fixture(scope="session")
def cfg():
    """The default config at the paper's physics (2 kHz), for the env and reward tests."""
    return compose(["sim=paper"])


@pytest.fixture(scope="session")
def model(cfg):
    from gaitlab.envs.robot import build_model

    return build_model(cfg.robot, cfg.sim)


@pytest.fixture
def env(cfg, model):
    from gaitlab.envs.biped import SineGaitEnv

    environment = SineGaitEnv(cfg, model=model)
    environment.reset(seed=0)
    yield environment
    environment.close()


@pytest.fixture
def tiny_overrides(tmp_path):
    """Overrides for a few-thousand-sample training run inside tmp_path."""
    return [*TINY, f"run.root={tmp_path / 'runs'}"]


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory):
    """A tiny training run (2048 samples), trained once per session; copy it before changing it."""
    from gaitlab.train import train

    return train(compose([*TINY, "train.total_timesteps=2048", "run.name=tiny",
                          f"run.root={tmp_path_factory.mktemp('trained')}"])).root


@pytest.fixture
def tiny_run(trained_run, tmp_path):
    """A private copy of `trained_run` in tmp_path/runs/tiny."""
    import shutil

    return Path(shutil.copytree(trained_run, tmp_path / "runs" / "tiny"))
