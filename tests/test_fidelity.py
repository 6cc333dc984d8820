"""`gaitlab fidelity`: a physics preset against the paper's 2 kHz under the same actions."""

import numpy as np
import pytest

from gaitlab import fidelity
from gaitlab.config import compose
from gaitlab.errors import GaitlabError
from gaitlab.grid import evaluate_grid


def test_the_worst_divergence_is_the_largest_of_each_seeds_at_each_time():
    candidate = compose(["sim=fast"])
    worst = fidelity.worst_divergence(candidate, seconds=0.3, seeds=2)
    reference = fidelity.paper_physics(candidate)
    tables = [fidelity.divergence(reference, candidate, fidelity.smooth_random_actions(10, seed), seed).set_index("t")
              for seed in range(2)]
    np.testing.assert_array_equal(worst.to_numpy(), np.fmax(tables[0].to_numpy(), tables[1].to_numpy()))
    assert worst.index[-1] == pytest.approx(0.3) and (worst.to_numpy() > 0).any()  # 500 Hz is not 2 kHz
    assert not fidelity.worst_divergence(reference, seconds=0.3, seeds=1).to_numpy().any()  # 2 kHz is itself


def test_a_grid_refuses_overrides_before_it_evaluates(tiny_run):
    with pytest.raises(GaitlabError, match="^style.clearance=0.2: the grid evaluates the policy at its own points"):
        evaluate_grid(tiny_run, overrides=["style.clearance=0.2"])


def test_a_grid_of_a_fixed_style_run_is_its_one_point_and_says_so(tiny_run, tmp_path, capsys):
    import pandas as pd

    evaluate_grid(tiny_run, episodes=1, out=tmp_path)
    assert len(pd.read_csv(tmp_path / "grid.csv")) == 1
    assert "trained at one style and command (no ranges): its grid is that one point" in capsys.readouterr().err


def test_cli_fidelity_says_where_the_rollouts_end_before_the_asked_seconds():
    from typer.testing import CliRunner

    from gaitlab.cli import app

    result = CliRunner().invoke(app, ["fidelity", "sim=fast", "--seconds", "3", "--seeds", "1"])
    assert result.exit_code == 0, result.output
    assert "the rollouts end at" in result.stderr and "of 3: the episodes ended" in result.stderr
    assert "worst of 1 seeds" in result.stdout
