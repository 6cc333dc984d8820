"""`gaitlab eval RUN --robustness`: the disturbances do what they say on real MuJoCo states, the
summary reads the trials right, and a reduced protocol on the shipped policy tells a kick it survives
from one it cannot."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gaitlab import robustness
from gaitlab.config import compose
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.envs.dynamics import noise_amplitudes

PAPER_FORWARD = Path(__file__).resolve().parents[1] / "assets" / "policies" / "paper-forward"


@pytest.fixture(scope="module")
def env():
    environment = SineGaitEnv(compose([]))
    environment.reset(seed=0)
    yield environment
    environment.close()


def test_a_kick_changes_the_pelvis_velocity_once_by_its_size_in_its_direction(env):
    before = env.pelvis_velocity()[:2].copy()
    kick = robustness.kick(1.5, 90.0)
    kick(env, 0.0)
    np.testing.assert_allclose(env.pelvis_velocity()[:2] - before, [0.0, 1.5], atol=1e-12)
    kick(env, 0.03)  # later steps of the same disturbance
    np.testing.assert_allclose(env.pelvis_velocity()[:2] - before, [0.0, 1.5], atol=1e-12)


def test_a_push_holds_its_force_on_the_pelvis_for_its_duration_only(env):
    push = robustness.push(80.0, 180.0, 0.2)
    push(env, 0.18)
    np.testing.assert_allclose(env.data.xfrc_applied[env.layout.pelvis_body], [-80.0, 0, 0, 0, 0, 0], atol=1e-9)
    push(env, 0.21)
    assert not env.data.xfrc_applied.any()


def test_noise_reaches_the_state_channels_and_not_the_phase_or_the_command(env):
    amplitude = noise_amplitudes(env.layout, env.observation_space.shape[0])
    assert amplitude.shape == env.observation_space.shape
    assert amplitude[0] == 0.05 and amplitude[5] == 0.01 and amplitude[19] == 0.1 and amplitude[22] == 0.2
    assert amplitude[25] == 1.5 and not amplitude[39:].any()  # phase 39-40, command 41-42


def test_the_summary_takes_the_largest_kick_and_force_survived_at_every_phase():
    rows = [("kick", 0.5, 0.0, 0.0, True), ("kick", 0.5, 0.0, math.pi, True),
            ("kick", 1.0, 0.0, 0.0, True), ("kick", 1.0, 0.0, math.pi, False),  # 1.0 not at every phase
            ("kick", 1.5, 0.0, 0.0, True), ("kick", 1.5, 0.0, math.pi, True),  # not counted: 1.0 failed
            ("force", 10.0, 0.0, 0.0, True), ("force", 20.0, 0.0, 0.0, True), ("force", 30.0, 0.0, 0.0, False),
            ("force", 10.0, 0.0, math.pi, True), ("force", 20.0, 0.0, math.pi, False)]
    table = pd.DataFrame([dict(zip(["test", "value", "direction_deg", "phase", "survived"], row)) for row in rows],
                         columns=robustness.COLUMNS)
    summary = robustness.summarize(table, robustness.Protocol())
    assert summary["by_direction"]["0"] == {"kick": 0.5, "force": 10.0}
    assert summary["kick_survival"] == {"0.5": 1.0, "1": 0.5, "1.5": 1.0}
    assert summary["undisturbed"] is None  # not tried here
    assert not robustness.summary_lines(summary)[0].startswith("falls")


def test_a_policy_that_falls_undisturbed_is_said_to_before_its_kicks():
    rows = [("undisturbed", 0.0, 0.0, 0.0, False), ("kick", 0.5, 0.0, 0.0, False)]
    table = pd.DataFrame([dict(zip(["test", "value", "direction_deg", "phase", "survived"], row)) for row in rows],
                         columns=robustness.COLUMNS)
    summary = robustness.summarize(table, robustness.Protocol())
    assert summary["undisturbed"] is False
    first, second = robustness.summary_lines(summary)[:2]
    assert first.startswith("falls undisturbed within 7 s: every kick and force trial below ends in that fall")
    assert second == "kicks survived   0.5 m/s 0 of 16"


def test_a_reduced_protocol_on_the_shipped_policy_survives_no_kick_and_falls_from_a_large_one(tmp_path):
    protocol = robustness.Protocol(kick_sizes=(0.0, 4.0), directions=1, phases=(0.0,), force_step=400.0,
                                   force_limit=400.0, frictions=(1.0,), mass_scales=(), latencies=(), noise_levels=(0.0,))
    summary = robustness.report(PAPER_FORWARD, protocol, out=tmp_path, show_progress=False)
    table = pd.read_csv(tmp_path / robustness.ROBUSTNESS_CSV)
    kicks = table[table.test == "kick"].set_index("value").survived
    assert bool(kicks[0.0]) and not bool(kicks[4.0])
    assert summary["by_direction"]["0"] == {"kick": 0.0, "force": 0.0}  # 400 N for 0.2 s: about 2.5 m/s of kick
    assert summary["walks"] == {"friction": {"1": True}, "noise": {"0": True}}  # the nominal model, walking
    assert json.loads((tmp_path / robustness.ROBUSTNESS_JSON).read_text())["kick_survival"] == {"0": 1.0, "4": 0.0}
    assert (tmp_path / "robustness.png").stat().st_size > 0
    assert summary["undisturbed"] is True
    assert summary["model"]["timesteps"] > 0 and summary["dynamics"] == "nominal"  # what was tested, on what
    lines = robustness.summary_lines(summary)
    assert lines[0] == "kicks survived   0 m/s 1 of 1, 4 m/s 0 of 1"
    assert lines[2].split()[-1] == "none" and lines[-1] == "walks at x legged_gym's sensor noise: 0 yes"


def test_a_checkpoints_report_goes_beside_the_runs_own_and_says_what_it_tested(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "config.yaml").write_text((PAPER_FORWARD / "config.yaml").read_text())
    checkpoint = run / "checkpoints" / "step_000004194304.zip"
    checkpoint.write_bytes((PAPER_FORWARD / "model.zip").read_bytes())
    protocol = robustness.Protocol(kick_sizes=(0.0,), directions=1, phases=(0.0,), force_step=400.0, force_limit=400.0,
                                   frictions=(), mass_scales=(), latencies=(), noise_levels=())
    summary = robustness.report(run, protocol, show_progress=False, checkpoint=checkpoint)
    assert summary["folder"] == str(run / "eval" / "step_000004194304") and not (run / "eval" / "robustness.json").exists()
    written = json.loads((run / "eval" / "step_000004194304" / robustness.ROBUSTNESS_JSON).read_text())
    assert written["model"]["path"] == str(checkpoint) and written["overrides"] == robustness.PROTOCOL_OVERRIDES


def test_the_plot_summary_compares_runs_by_their_robustness_and_leaves_it_blank_without():
    from gaitlab.plots.summary import robustness_columns

    summary = {"by_direction": {"0": {"kick": 1.0, "force": 60.0}, "90": {"kick": 0.5, "force": 20.0},
                                "180": {"kick": 0.0, "force": 30.0}},
               "kick_survival": {"0.5": 1.0, "1": 0.5}}
    assert robustness_columns(summary) == {"kicks_survived": 0.75, "largest_kick_least": 0.0,
                                           "largest_force_least": 20.0, "largest_force_median": 30.0}
    assert robustness_columns(None) == dict.fromkeys(robustness_columns(summary))
