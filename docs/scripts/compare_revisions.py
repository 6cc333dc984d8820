"""Training throughput of two gaitlab revisions, measured side by side on one machine.

    python docs/scripts/compare_revisions.py REV [--rounds 5] [--seconds 20] [--threads 1] [KEY=VALUE ...]

REV (a commit, a branch, HEAD~1) is checked out into a temporary git worktree; each round runs one
measurement per revision in a fresh process that imports that revision's code, alternating
revisions, so that a machine that gets busier or quieter affects both alike. Two stages, each with
`--threads` physics threads (train.threads; default 1, one core) and one torch thread, 16 envs at
the default config plus the overrides:

- `vec_env`: samples/s of the vector env alone, stepping with the actions of the shipped
  assets/policies/paper-forward (a walking gait; the policy's forward pass is not timed);
- `training`: samples/s of SB3 PPO's learn() on the recipe (collection and update), from scratch.

Prints each stage's median per revision and the ratio this tree / REV. Run it on an idle machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

MEASURE = r"""
import json, sys, time
import numpy as np, torch
torch.set_num_threads(1)
torch.set_flush_denormal(True)
import gaitlab
from gaitlab.config import compose
from gaitlab.train import build_ppo
stage, seconds, threads, overrides = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4:]
cfg = compose([*overrides, f"train.threads={threads}", "train.torch_threads=1"])
venv = gaitlab.make_vec_env(cfg)
if stage == "vec_env":
    policy = gaitlab.load_policy(POLICY)
    venv.seed(0)
    obs = venv.reset()
    steps, spent = 0, 0.0
    while spent < seconds:
        actions, _ = policy.predict(obs, deterministic=True)
        start = time.perf_counter()
        obs, _, _, _ = venv.step(actions)
        spent += time.perf_counter() - start
        steps += 1
    rate = steps * venv.num_envs / spent
else:
    model = build_ppo(cfg, venv)
    rollout = cfg.ppo.n_steps * venv.num_envs
    model.learn(rollout)  # warm-up: the first update allocates
    updates = max(1, round(seconds * 600 / rollout))
    start = time.perf_counter()
    model.learn(updates * rollout, reset_num_timesteps=False)
    rate = updates * rollout / (time.perf_counter() - start)
print(json.dumps({"rate": rate}))
"""


def measure(source: Path, stage: str, seconds: float, threads: int, overrides: list[str]) -> float:
    code = MEASURE.replace("POLICY", repr(str(ROOT / "assets" / "policies" / "paper-forward")))
    done = subprocess.run([sys.executable, "-c", code, stage, str(seconds), str(threads), *overrides], cwd=source,
                          env={**_environment(), "PYTHONPATH": str(source)}, capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"{source}: {stage} failed: {done.stderr.strip().splitlines()[-1]}")
    return json.loads(done.stdout.strip().splitlines()[-1])["rate"]


def _environment() -> dict[str, str]:
    import os

    return {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rev", help="the revision to compare with, e.g. HEAD~1")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=20.0, help="seconds per stage and measurement")
    parser.add_argument("--threads", type=int, default=1, help="physics threads (train.threads) per measurement")
    parser.add_argument("overrides", nargs="*", help="config overrides for both, e.g. sim=paper")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        other = Path(folder) / "other"
        subprocess.run(["git", "worktree", "add", "--detach", str(other), args.rev], cwd=ROOT, check=True,
                       capture_output=True)
        # The package maps conf/ and sweeps/ into gaitlab.conf and gaitlab.sweeps (pyproject.toml); on
        # PYTHONPATH the checkout needs them inside gaitlab/, or the installed tree's would be imported.
        for folder_name in ("conf", "sweeps"):
            (other / "gaitlab" / folder_name).symlink_to(other / folder_name)
        try:
            sources = {args.rev: other, "this tree": ROOT}
            rates = {(name, stage): [] for name in sources for stage in ("vec_env", "training")}
            for round_number in range(args.rounds):
                for stage in ("vec_env", "training"):
                    for name, source in sources.items():
                        rates[name, stage].append(measure(source, stage, args.seconds, args.threads, args.overrides))
                print(f"round {round_number + 1}/{args.rounds} done", file=sys.stderr, flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(other)], cwd=ROOT, capture_output=True)
    print(f"{'stage':10s} {args.rev:>14s} {'this tree':>14s} {'ratio':>7s}  (samples/s, median of {args.rounds} rounds, {args.threads} physics thread(s))")
    for stage in ("vec_env", "training"):
        before, after = (statistics.median(rates[name, stage]) for name in sources)
        print(f"{stage:10s} {before:14.0f} {after:14.0f} {after / before:7.2f}")


if __name__ == "__main__":
    main()
