"""Every policy in assets/policies loads with today's code and walks in its own style
(each folder's README.md has its full evaluation)."""

import zipfile
from pathlib import Path

import pytest

from gaitlab import config as config_module
from gaitlab import policies
from gaitlab.evaluate import evaluate

SHIPPED = sorted(path.parent for path in (Path(__file__).resolve().parents[1] / "assets" / "policies").glob("*/model.zip"))
STEPS = 167  # 5 s: six strides of 0.84 s after the metrics' warm-up


def test_the_policies_are_shipped():
    assert "paper-forward" in {policy.name for policy in SHIPPED}


@pytest.mark.parametrize("policy", SHIPPED, ids=[policy.name for policy in SHIPPED])
def test_a_shipped_policy_walks_for_five_seconds_in_its_style_at_its_command(policy, tmp_path):
    style = config_module.load(policy / "config.yaml").style
    result = evaluate(policy, episodes=2, overrides=[f"task.episode_steps={STEPS}"], out=tmp_path)["mean"]
    assert result["survival_steps"] == STEPS  # no fall and no tracking termination
    assert result["period_velocity_error"] < 0.1
    assert result["clearance"] == pytest.approx(style.clearance, abs=0.02)
    assert result["stride_period"] == pytest.approx(style.period, rel=0.05)


@pytest.mark.parametrize("policy", SHIPPED, ids=[policy.name for policy in SHIPPED])
def test_a_shipped_policy_is_the_policy_alone(policy):
    with zipfile.ZipFile(policy / "model.zip") as archive:
        assert "policy.optimizer.pth" not in archive.namelist()
    assert policies.load(policy)[1].timesteps > 0
