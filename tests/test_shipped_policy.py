"""The policy in assets/policies loads with today's code and walks (docs/results.md has the full evaluation)."""

from pathlib import Path

import pytest

from gaitlab.evaluate import evaluate

POLICY = Path(__file__).resolve().parents[1] / "assets" / "policies" / "paper-forward"


def test_the_shipped_policy_walks_for_five_seconds_at_the_commanded_speed(tmp_path):
    result = evaluate(POLICY, episodes=2, overrides=["task.episode_steps=167"], out=tmp_path)["mean"]
    assert result["survival_steps"] == 167  # 5 s, no fall and no tracking termination
    assert result["period_velocity_error"] < 0.1
    assert result["clearance"] == pytest.approx(0.12, abs=0.02)


def test_every_shipped_policy_is_the_policy_alone():
    import zipfile

    from gaitlab import policies

    for model in POLICY.parent.glob("*/model.zip"):
        with zipfile.ZipFile(model) as archive:
            assert "policy.optimizer.pth" not in archive.namelist(), model
        assert policies.load(model)[1].timesteps > 0
