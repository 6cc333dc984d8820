"""`gaitlab bench` measures every stage and reports ratios to their limits (no speed is asserted)."""

import json

import numpy as np
from typer.testing import CliRunner

import torch

from gaitlab.bench import STAGES, _matmul_flops_per_sample, _Workload, run_bench
from gaitlab.cli import app
from gaitlab.config import compose
from gaitlab.envs.robot import build_model


def test_workload_replays_what_the_envs_did():
    cfg = compose(["train.n_envs=3"])
    model = build_model(cfg.robot, cfg.sim)
    first = _Workload.record(cfg, model, 3, seconds=0.0)
    again = _Workload.record(cfg, model, 3, seconds=0.0)
    assert first.actions.shape == (1, 3, 10) and first.qpos.shape[:2] == (1, 3)
    np.testing.assert_array_equal(first.actions, again.actions)
    np.testing.assert_array_equal(first.qpos, again.qpos)


def test_every_stage_is_measured_with_its_ratio():
    result = run_bench(compose(["ppo=tiny", "train.n_envs=2", "train.threads=2", "train.torch_threads=1"]),
                       seconds=0.2, rounds=1)
    assert list(result.values) == list(STAGES)
    assert all(value > 0 for value in result.values.values())
    assert set(result.ratios) == {"vec_env", "dummy_vec_env", "subproc_vec_env", "training", "update_compute"}
    assert all(np.isfinite(ratio) and ratio > 0 for ratio in result.ratios.values())


def test_update_work_counts_forward_and_both_gradients_but_not_the_observations():
    net = torch.nn.Sequential(torch.nn.Linear(7, 32), torch.nn.ReLU(), torch.nn.Linear(32, 3))
    # forward 2 x 7 x 32 and the weights' gradient 2 x 7 x 32; then forward, both gradients 3 x 2 x 32 x 3
    assert _matmul_flops_per_sample(net, observation_size=7) == 4 * 7 * 32 + 6 * 32 * 3


def test_cli_prints_a_table_and_a_final_json_line(tmp_path):
    out = tmp_path / "bench.json"
    result = CliRunner().invoke(app, ["bench", "train.n_envs=2", "--seconds", "0.1", "--rounds", "1",
                                      "--physics-only", "--out", str(out)])
    assert result.exit_code == 0, result.output
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith("gaitlab bench: ") and "(1) ceiling" in result.stdout
    figures = json.loads(lines[-1])
    assert figures == json.loads(out.read_text())
    assert figures["n_envs"] == 2 and figures["ceiling"] > 0 and figures["vec_env"] > 0
    assert figures["robot"] == "cassie" and lines[0].startswith("gaitlab bench: robot=cassie, ")
