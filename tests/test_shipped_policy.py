"""Every policy in assets/policies loads with today's code and walks in its own style
(each folder's README.md has its full evaluation)."""

import zipfile
from pathlib import Path

import pytest

from gaitlab import config as config_module
from gaitlab import policies
from gaitlab.evaluate import evaluate
from gaitlab.schema import ranged

SHIPPED = sorted(path.parent for path in (Path(__file__).resolve().parents[1] / "assets" / "policies").glob("*/model.zip"))
STEPS = 167  # 5 s: about 3.6 periods of 0.84 s after the metrics' 2 s warm-up
# A policy trained on ranges (style=range command=range) is tested at the paper's style and command.
PAPER_POINT = ("style.clearance=0.12", "style.double_support_ratio=0.2", "style.period=0.84",
               "command.vx=0.6", "command.vy=0.0")


def test_paper_forward_is_shipped():
    assert "paper-forward" in {policy.name for policy in SHIPPED}


@pytest.mark.parametrize("policy", SHIPPED, ids=[policy.name for policy in SHIPPED])
def test_a_shipped_policy_walks_for_five_seconds_in_its_style_at_its_command(policy, tmp_path):
    cfg = config_module.load(policy / "config.yaml")
    point = list(PAPER_POINT) if ranged(cfg.style) or ranged(cfg.command) else []
    result = evaluate(policy, episodes=2, overrides=[f"task.episode_steps={STEPS}", *point], out=tmp_path)["mean"]
    assert result["survival_steps"] == STEPS  # no fall and no tracking termination
    assert result["period_velocity_error"] < 0.1
    assert result["clearance"] == pytest.approx(result["clearance_target"], abs=0.02)
    assert result["stride_period"] == pytest.approx(result["stride_period_target"], rel=0.05)


@pytest.mark.parametrize("policy", SHIPPED, ids=[policy.name for policy in SHIPPED])
def test_a_shipped_policy_is_the_policy_alone(policy):
    with zipfile.ZipFile(policy / "model.zip") as archive:
        assert "policy.optimizer.pth" not in archive.namelist()
    assert policies.load(policy)[1].timesteps > 0
