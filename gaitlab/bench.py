"""`gaitlab bench`: where training time goes, measured against the physics ceiling.

Every figure is measured in one process, interleaved round by round on the same compiled model, so
that a machine that gets busier or quieter affects all of them alike; each is the median of its rounds.
"""

from __future__ import annotations

import json
import statistics
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable

import mujoco
import numpy as np
import torch

from gaitlab.config import Config, default_threads
from gaitlab.envs.cassie import CassieSineEnv
from gaitlab.envs.robot import CassieLayout, build_model
from gaitlab.vec_env import ThreadedVecEnv


@dataclass
class BenchResult:
    """Samples (control steps) per second of each stage, and the PPO update's seconds."""

    machine: dict
    ceiling: float
    vec_env: float
    dummy_vec_env: float
    subproc_vec_env: float
    ppo_update_s: float
    training: float

    @property
    def training_limit(self) -> float:
        """Samples/s if training cost only the physics ceiling plus one update per rollout."""
        return self.machine["rollout_samples"] / (self.machine["rollout_samples"] / self.ceiling + self.ppo_update_s)

    def rows(self) -> list[tuple[str, float, float, str]]:
        """(stage, value, ratio to its limit, unit)."""
        return [
            ("(1) ceiling: bare mj_step, all threads", self.ceiling, 1.0, "samples/s"),
            ("(2) gaitlab ThreadedVecEnv, random actions", self.vec_env, self.vec_env / self.ceiling, "samples/s"),
            ("(3a) SB3 DummyVecEnv", self.dummy_vec_env, self.dummy_vec_env / self.ceiling, "samples/s"),
            ("(3b) SB3 SubprocVecEnv", self.subproc_vec_env, self.subproc_vec_env / self.ceiling, "samples/s"),
            ("(4) PPO update, one full rollout", self.ppo_update_s, float("nan"), "s"),
            ("(5) PPO training end to end", self.training, self.training / self.training_limit, "samples/s"),
        ]

    def table(self) -> str:
        m = self.machine
        lines = [f"gaitlab bench: {m['cores']} cores, {m['n_envs']} envs, {m['threads']} physics threads, "
                 f"sim={m['sim']} ({m['substeps']} substeps), {m['rounds']} rounds of {m['seconds']:g} s",
                 f"{'stage':46s} {'value':>10s} {'ratio':>7s}  unit"]
        for name, value, ratio, unit in self.rows():
            ratio_text = "" if np.isnan(ratio) else f"{ratio:.2f}"
            lines.append(f"{name:46s} {value:10.1f} {ratio_text:>7s}  {unit}")
        lines.append(f"{'    limit for (5): (1) plus (4) per rollout':46s} {self.training_limit:10.1f}")
        return "\n".join(lines)

    def json(self) -> str:
        return json.dumps({**self.machine, "ceiling": self.ceiling, "vec_env": self.vec_env,
                           "dummy_vec_env": self.dummy_vec_env, "subproc_vec_env": self.subproc_vec_env,
                           "ppo_update_s": self.ppo_update_s, "training": self.training,
                           "training_limit": self.training_limit})


def run_bench(cfg: Config, seconds: float = 3.0, rounds: int = 3) -> BenchResult:
    """Measures the five stages of issue #3 for `cfg` (n_envs, threads, sim and ppo presets)."""
    n_envs, threads = cfg.train.n_envs, cfg.train.threads or default_threads()
    model = build_model(cfg.robot, cfg.sim)
    stages: dict[str, Callable[[], float]] = {
        "ceiling": _ceiling(cfg, model, n_envs, threads, seconds),
        "vec_env": _vec_env_rate(ThreadedVecEnv(
            [CassieSineEnv(cfg, model=model) for _ in range(n_envs)], threads), seconds),
        "dummy_vec_env": _sb3_rate(cfg, "dummy", n_envs, seconds),
        "subproc_vec_env": _sb3_rate(cfg, "subproc", n_envs, seconds),
    }
    ppo_update, training = _ppo_stages(cfg, model, n_envs, threads, seconds)
    stages["ppo_update_s"], stages["training"] = ppo_update, training
    measured: dict[str, list[float]] = {name: [] for name in stages}
    for _ in range(rounds):
        for name, measure in stages.items():
            measured[name].append(measure())
    machine = {"cores": default_threads(), "n_envs": n_envs, "threads": threads, "sim": cfg.sim.name,
               "substeps": cfg.sim.substeps, "rounds": rounds, "seconds": seconds,
               "rollout_samples": cfg.ppo.n_steps * n_envs, "torch": torch.__version__, "mujoco": mujoco.__version__}
    return BenchResult(machine=machine, **{name: statistics.median(values) for name, values in measured.items()})


def _timed(step: Callable[[], int], seconds: float) -> float:
    """Calls `step` (which returns how many samples it made) for about `seconds`; samples per second."""
    samples, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        samples += step()
    return samples / elapsed


def _ceiling(cfg: Config, model: mujoco.MjModel, n_envs: int, threads: int, seconds: float) -> Callable[[], float]:
    """Bare MjData copies, one mj_step(nstep=substeps) each per control step, split over the threads.

    They get random PD targets around the standing pose and restart from it after a fall, as the
    env's do, so that contacts (and thus the cost of a step) are alike.
    """
    layout = CassieLayout.of(model)
    nominal = np.tile(cfg.robot.nominal_targets, 2)
    height = layout.root_qpos.start + 2
    datas = [mujoco.MjData(model) for _ in range(n_envs)]
    bounds = np.linspace(0, n_envs, threads + 1).round().astype(int)
    parts = [datas[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
    targets = [nominal + np.random.default_rng(i).uniform(-1, 1, (256, len(part), nominal.size))
               for i, part in enumerate(parts)]
    counter = [0]
    pool = ThreadPoolExecutor(threads)

    def restart(data: mujoco.MjData) -> None:
        mujoco.mj_resetData(model, data)
        data.qpos[:] = layout.home_qpos

    for data in datas:
        restart(data)

    def step_part(part: list, part_targets: np.ndarray) -> None:
        for data, target in zip(part, part_targets):
            data.ctrl[layout.motor_actuators] = target
            mujoco.mj_step(model, data, nstep=cfg.sim.substeps)
            if data.qpos[height] < cfg.task.min_pelvis_height:
                restart(data)

    def step() -> int:
        row = counter[0] % 256
        counter[0] += 1
        for future in [pool.submit(step_part, part, t[row]) for part, t in zip(parts, targets)]:
            future.result()
        return n_envs

    return lambda: _timed(step, seconds)


def _vec_env_rate(venv, seconds: float) -> Callable[[], float]:
    rng = np.random.default_rng(0)
    venv.seed(0)
    venv.reset()
    shape = (venv.num_envs, *venv.action_space.shape)

    def step() -> int:
        venv.step(rng.uniform(-1, 1, shape).astype(np.float32))
        return venv.num_envs

    return lambda: _timed(step, seconds)


def _sb3_rate(cfg: Config, kind: str, n_envs: int, seconds: float) -> Callable[[], float]:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    factory = _EnvFactory(cfg)
    venv = DummyVecEnv([factory] * n_envs) if kind == "dummy" else SubprocVecEnv([factory] * n_envs)
    return _vec_env_rate(venv, seconds)


class _EnvFactory:
    """A picklable env constructor for SubprocVecEnv's worker processes."""

    def __init__(self, cfg: Config):
        self.cfg = cfg

    def __call__(self) -> CassieSineEnv:
        return CassieSineEnv(self.cfg)


def _ppo_stages(cfg: Config, model: mujoco.MjModel, n_envs: int, threads: int,
                seconds: float) -> tuple[Callable[[], float], Callable[[], float]]:
    """(4) one PPO update on a full rollout buffer, and (5) end-to-end training samples/s."""
    from stable_baselines3.common.logger import Logger

    from gaitlab.train import TrainingThreads, build_ppo

    venv = ThreadedVecEnv([CassieSineEnv(cfg, model=model) for _ in range(n_envs)], threads)
    ppo = build_ppo(cfg, venv)
    ppo.set_logger(Logger(folder=None, output_formats=[]))
    thread_switch = TrainingThreads(cfg)
    ppo.learn(cfg.ppo.n_steps * n_envs, callback=thread_switch)  # warm-up; fills the rollout buffer

    def update() -> float:
        torch.set_num_threads(thread_switch.update)
        start = time.perf_counter()
        ppo.train()
        return time.perf_counter() - start

    def training() -> float:
        rollout = cfg.ppo.n_steps * n_envs
        iterations = max(1, round(seconds * 300 / rollout))  # ~seconds at a few hundred samples/s
        start = time.perf_counter()
        ppo.learn(iterations * rollout, callback=thread_switch, reset_num_timesteps=False)
        return iterations * rollout / (time.perf_counter() - start)

    return update, training
