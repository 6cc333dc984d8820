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

from gaitlab.config import default_threads
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.envs.robot import RobotLayout, build_model
from gaitlab.schema import Config
from gaitlab.vec_env import ThreadedVecEnv


# Stage: (label, unit). Ratios: (2) and (3) to (1); (5) to (1) plus (4) per rollout; (4b) to (6).
STAGES = {
    "ceiling": ("(1) ceiling: bare mj_step, all threads", "samples/s"),
    "vec_env": ("(2) gaitlab ThreadedVecEnv, random actions", "samples/s"),
    "dummy_vec_env": ("(3a) SB3 DummyVecEnv", "samples/s"),
    "subproc_vec_env": ("(3b) SB3 SubprocVecEnv", "samples/s"),
    "ppo_update_s": ("(4) PPO update, one full rollout", "s"),
    "update_compute": ("(4b) the update's matmul work", "GFLOP/s"),
    "training": ("(5) PPO training end to end", "samples/s"),
    "matmul": ("(6) torch matmul, batch x 512 @ 512 x 512", "GFLOP/s"),
}


@dataclass
class BenchResult:
    """Each measured stage's median over the rounds, and its median ratio to its limit."""

    machine: dict
    values: dict[str, float]
    ratios: dict[str, float]

    def table(self) -> str:
        m = self.machine
        lines = [f"gaitlab bench: robot={m['robot']}, {m['cores']} cores, {m['n_envs']} envs, {m['threads']} physics threads, "
                 f"sim={m['sim']} ({m['substeps']} substeps), ppo={m['ppo']}, {m['rounds']} rounds of {m['seconds']:g} s",
                 f"{'stage':46s} {'value':>10s} {'ratio':>7s}  unit"]
        for key, value in self.values.items():
            label, unit = STAGES[key]
            ratio = f"{self.ratios[key]:.2f}" if key in self.ratios else ""
            lines.append(f"{label:46s} {value:10.1f} {ratio:>7s}  {unit}")
        return "\n".join(lines)

    def json(self) -> str:
        return json.dumps({**self.machine, **self.values, "ratios": self.ratios})


def run_bench(cfg: Config, seconds: float = 2.0, rounds: int = 5, physics_only: bool = False) -> BenchResult:
    """Measures the stages of issue #3 for `cfg` (n_envs, threads, sim and ppo presets).

    Stages (1)-(3) all do the same physics: the envs replay one seeded sequence of random actions
    from a seeded reset, and the ceiling replays the MjData states those envs passed through.
    `physics_only` measures (1) and (2) alone.
    """
    n_envs, threads = cfg.train.n_envs, cfg.train.threads or default_threads()
    model = build_model(cfg.robot, cfg.sim)
    workload = _Workload.record(cfg, model, n_envs, seconds)
    stages: dict[str, Callable[[], float]] = {
        "ceiling": _ceiling(cfg, model, workload, threads),
        "vec_env": _vec_env_rate(ThreadedVecEnv([SineGaitEnv(cfg, model=model) for _ in range(n_envs)], threads),
                                 workload),
    }
    if not physics_only:
        stages["dummy_vec_env"] = _sb3_rate(cfg, "dummy", workload)
        stages["subproc_vec_env"] = _sb3_rate(cfg, "subproc", workload)
        stages.update(_ppo_stages(cfg, model, n_envs, threads, seconds))
    measured: dict[str, list[float]] = {name: [] for name in stages}
    for _ in range(rounds):
        for name, measure in stages.items():
            measured[name].append(measure())
    machine = {"robot": cfg.robot.name, "cores": default_threads(), "n_envs": n_envs, "threads": threads, "sim": cfg.sim.name,
               "ppo": cfg.ppo.name, "substeps": cfg.sim.substeps, "rounds": rounds, "seconds": seconds,
               "control_steps": len(workload.actions), "rollout_samples": cfg.ppo.n_steps * n_envs,
               "torch_threads": cfg.train.torch_threads, "torch": torch.__version__, "mujoco": mujoco.__version__}
    return BenchResult(machine, {name: statistics.median(values) for name, values in measured.items()},
                       _ratios(measured, machine["rollout_samples"]))


def _ratios(measured: dict[str, list[float]], rollout: int) -> dict[str, float]:
    """Each stage's ratio to its limit, as the median of the ratios within each round.

    This machine's speed drifts by tens of percent within a minute, so a ratio is taken between
    figures measured a few seconds apart, not between medians.
    """
    ceiling = np.array(measured["ceiling"])
    ratios = {name: statistics.median(np.divide(measured[name], ceiling))
              for name in ("vec_env", "dummy_vec_env", "subproc_vec_env") if name in measured}
    if "training" in measured:
        limits = rollout / (rollout / ceiling + np.array(measured["ppo_update_s"]))
        ratios["training"] = statistics.median(np.divide(measured["training"], limits))
        ratios["update_compute"] = statistics.median(np.divide(measured["update_compute"], measured["matmul"]))
    return ratios


SEED = 0


@dataclass
class _Workload:
    """A seeded action sequence (steps, n_envs, 10) and the MjData states the envs start each step from."""

    actions: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    warmstart: np.ndarray

    @classmethod
    def record(cls, cfg: Config, model: mujoco.MjModel, n_envs: int, seconds: float) -> "_Workload":
        """Steps the envs one by one for about `seconds`, keeping their states."""
        envs = [SineGaitEnv(cfg, model=model) for _ in range(n_envs)]
        rng = np.random.default_rng(SEED)
        for i, env in enumerate(envs):
            env.reset(seed=SEED + i)
        actions, qpos, qvel, warmstart = [], [], [], []
        start = time.perf_counter()
        while time.perf_counter() - start < seconds or not actions:
            action = rng.uniform(-1, 1, (n_envs, *envs[0].action_space.shape)).astype(np.float32)
            qpos.append([env.data.qpos.copy() for env in envs])
            qvel.append([env.data.qvel.copy() for env in envs])
            warmstart.append([env.data.qacc_warmstart.copy() for env in envs])
            actions.append(action)
            for env, a in zip(envs, action):
                _, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    env.reset()
        return cls(np.array(actions), np.array(qpos), np.array(qvel), np.array(warmstart))


def _timed(step: Callable[[int], None], steps: int, n_envs: int) -> float:
    """Samples per second of `steps` calls to `step(k)`."""
    start = time.perf_counter()
    for k in range(steps):
        step(k)
    return steps * n_envs / (time.perf_counter() - start)


def _ceiling(cfg: Config, model: mujoco.MjModel, workload: _Workload, threads: int) -> Callable[[], float]:
    """Bare MjData copies, one mj_step(nstep=substeps) each per control step, split over the threads,
    each step starting from the state an env was in with that env's PD targets."""
    layout = RobotLayout.of(model, cfg.robot)
    nominal = np.asarray(cfg.robot.nominal_targets)
    limit = cfg.robot.action_limit
    steps, n_envs = workload.actions.shape[:2]
    datas = [mujoco.MjData(model) for _ in range(n_envs)]
    for data in datas:  # a humanoid's arms, held as the env holds them
        data.ctrl[layout.held_actuators] = layout.held_targets
    bounds = np.linspace(0, n_envs, threads + 1).round().astype(int)
    parts = [range(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
    pool = ThreadPoolExecutor(threads)

    def step_part(k: int, part: range) -> None:
        for i in part:
            data = datas[i]
            data.qpos[:] = workload.qpos[k, i]
            data.qvel[:] = workload.qvel[k, i]
            data.qacc_warmstart[:] = workload.warmstart[k, i]
            data.ctrl[layout.motor_actuators] = nominal + np.clip(workload.actions[k, i], -limit, limit)
            mujoco.mj_step(model, data, nstep=cfg.sim.substeps)

    def step(k: int) -> None:
        for future in [pool.submit(step_part, k, part) for part in parts]:
            future.result()

    return lambda: _timed(step, steps, n_envs)


def _vec_env_rate(venv, workload: _Workload) -> Callable[[], float]:
    """A VecEnv replaying the workload's actions from the same seeded reset."""
    steps = len(workload.actions)

    def measure() -> float:
        venv.seed(SEED)
        venv.reset()
        return _timed(lambda k: venv.step(workload.actions[k]), steps, venv.num_envs)

    return measure


def _sb3_rate(cfg: Config, kind: str, workload: _Workload) -> Callable[[], float]:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    factory = _EnvFactory(cfg)
    n_envs = workload.actions.shape[1]
    venv = DummyVecEnv([factory] * n_envs) if kind == "dummy" else SubprocVecEnv([factory] * n_envs)
    return _vec_env_rate(venv, workload)


class _EnvFactory:
    """A picklable env constructor for SubprocVecEnv's worker processes."""

    def __init__(self, cfg: Config):
        self.cfg = cfg

    def __call__(self) -> SineGaitEnv:
        return SineGaitEnv(self.cfg)


def _ppo_stages(cfg: Config, model: mujoco.MjModel, n_envs: int, threads: int,
                seconds: float) -> dict[str, Callable[[], float]]:
    """(4) one PPO update on a full rollout buffer, (4b) its rate of matmul work, (5) end-to-end
    training samples/s, and (6) torch's rate on the update's largest matmul, the update's ceiling."""
    from stable_baselines3.common.logger import Logger

    from gaitlab.callbacks import TorchSettings
    from gaitlab.train import build_ppo

    venv = ThreadedVecEnv([SineGaitEnv(cfg, model=model) for _ in range(n_envs)], threads)
    ppo = build_ppo(cfg, venv)
    ppo.set_logger(Logger(folder=None, output_formats=[]))
    torch_settings = TorchSettings(cfg)
    ppo.learn(cfg.ppo.n_steps * n_envs, callback=torch_settings)  # warm-up; fills the rollout buffer
    adam_steps = []  # one entry per optimizer step: target_kl may end an update early
    ppo.policy.optimizer.register_step_post_hook(lambda *_: adam_steps.append(1))
    flops_per_step = cfg.ppo.batch_size * _matmul_flops_per_sample(ppo.policy, venv.observation_space.shape[0])
    last_update = {}

    def update() -> float:
        torch.set_num_threads(torch_settings.update)
        adam_steps.clear()
        start = time.perf_counter()
        ppo.train()
        last_update.update(seconds=time.perf_counter() - start, steps=len(adam_steps))
        return last_update["seconds"]

    def update_compute() -> float:  # of the update just measured
        return last_update["steps"] * flops_per_step / last_update["seconds"] / 1e9

    def training() -> float:
        rollout = cfg.ppo.n_steps * n_envs
        iterations = max(1, round(seconds * 300 / rollout))  # ~seconds at a few hundred samples/s
        start = time.perf_counter()
        ppo.learn(iterations * rollout, callback=torch_settings, reset_num_timesteps=False)
        return iterations * rollout / (time.perf_counter() - start)

    def matmul() -> float:
        torch.set_num_threads(torch_settings.update)
        width = max(max(layer.in_features, layer.out_features) for layer in _linear_layers(ppo.policy))
        a, b = torch.randn(cfg.ppo.batch_size, width), torch.randn(width, width)
        calls = max(1, round(seconds * 40))
        start = time.perf_counter()
        for _ in range(calls):
            torch.mm(a, b)
        return calls * 2 * cfg.ppo.batch_size * width * width / (time.perf_counter() - start) / 1e9

    return {"ppo_update_s": update, "update_compute": update_compute, "training": training, "matmul": matmul}


def _linear_layers(policy: torch.nn.Module) -> list[torch.nn.Linear]:
    return [module for module in policy.modules() if isinstance(module, torch.nn.Linear)]


def _matmul_flops_per_sample(policy: torch.nn.Module, observation_size: int) -> int:
    """Multiply-adds x 2 of one sample's forward and backward pass through the policy's and value's
    linear layers: the forward, the weights' gradient and, except where the input is the
    observation, the input's gradient, each 2 x in x out."""
    return sum((4 if layer.in_features == observation_size else 6) * layer.in_features * layer.out_features
               for layer in _linear_layers(policy))
