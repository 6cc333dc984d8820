"""`gaitlab eval RUN --robustness`: a fixed protocol of disturbances and model changes on a run's policy.

On the nominal model, deterministic episodes at the run's style and command, each one change at a time
(apex's `eval_perturb.py` and `eval_sensitivity.py`, Playground's kicks; ../shared/notes/
robots-and-randomization.md, Part B):

- **kicks**: the pelvis velocity changed at once by 0.5-2.0 m/s in 8 directions, at two gait phases;
- **forces**: a pelvis force held for 0.2 s, from 10 N up by 10 N until the robot falls, per
  direction and phase;
- **friction** of every geom 0.3-1.5, **mass** of every body x0.8-1.2, **latency** of 0-2 control
  steps, **sensor noise** of 0-2 times legged_gym's level per channel, each for a whole episode.

A disturbance is survived when the robot has not fallen (pelvis outside [robot.min_base_height,
robot.max_base_height], or the physics diverged) 3 s after it; straying from the commanded path does
not end these episodes. Directions are counterclockwise from the walking direction (the command's). A
whole-episode condition counts as walking as an evaluation does (`criteria.walks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import mujoco
import numpy as np
import pandas as pd
from stable_baselines3.common.policies import BasePolicy

from gaitlab import config as config_module
from gaitlab import criteria, metrics, policies, rollout_config
from gaitlab.envs.biped import SineGaitEnv
from gaitlab.envs.dynamics import noise_amplitudes
from gaitlab.envs.robot import build_model
from gaitlab.evaluate import STEP_COLUMNS, one_torch_thread, provenance, results_folder, step_record
from gaitlab.figures import save_figure
from gaitlab.progress import Progress
from gaitlab.runs import EVAL_ROBUSTNESS, open_run, write_atomic
from gaitlab.errors import GaitlabError
from gaitlab.schema import Config, ranged

ROBUSTNESS_CSV, ROBUSTNESS_JSON, ROBUSTNESS_FIGURE = f"{EVAL_ROBUSTNESS}.csv", f"{EVAL_ROBUSTNESS}.json", EVAL_ROBUSTNESS
COLUMNS = ["test", "value", "direction_deg", "phase", "survived", "walks", "velocity_error"]


# The nominal model (a randomized run's too), where only falls end an episode.
PROTOCOL_OVERRIDES = rollout_config.as_deployed(["task.tracking_radius=1000.0"])


@dataclass(frozen=True)
class Protocol:
    """What is tried; the defaults are the fixed protocol that reports compare."""

    kick_sizes: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0)  # m/s
    directions: int = 8  # evenly from the walking direction (0 deg), counterclockwise
    phases: tuple[float, ...] = (0.0, math.pi)  # rad of the reference's phase when a disturbance starts
    settle: float = 4.0  # s of walking before a disturbance
    wait: float = 3.0  # s after it that the robot must not fall
    force_duration: float = 0.2  # s
    force_step: float = 10.0  # N: the first force and each increase
    force_limit: float = 600.0  # N: the search stops here
    frictions: tuple[float, ...] = (0.3, 0.4, 0.6, 0.8, 1.0, 1.2, 1.5)
    mass_scales: tuple[float, ...] = (0.8, 0.9, 1.0, 1.1, 1.2)
    latencies: tuple[int, ...] = (0, 1, 2)  # control steps
    noise_levels: tuple[float, ...] = (0.0, 1.0, 2.0)  # times gaitlab.envs.dynamics.NOISE
    walk_seconds: float = 10.0  # length of a whole-episode condition


def report(run: Path | str, protocol: Protocol = Protocol(), out: Path | str | None = None,
           show_progress: bool = True, checkpoint: Path | str | None = None) -> dict[str, Any]:
    """Runs `protocol` on a run's policy (or on `checkpoint`, a model file, with the run's config);
    writes robustness.csv (one row per trial), robustness.json (`summarize`, and the model it tested)
    and robustness.png/pdf (`figure`) into `out` (default RUN/eval; for a checkpoint RUN/eval/<its
    name>, as `gaitlab eval`) and returns the summary with the "folder" it wrote."""
    paths = open_run(run)
    cfg = config_module.load(paths.config, PROTOCOL_OVERRIDES, allow_groups=True)
    policy, source = policies.load(checkpoint if checkpoint is not None else paths.root, cfg.train.device)
    policies.check_fits(policy, cfg)
    if ranged(cfg.style) or ranged(cfg.command):
        raise GaitlabError(f"{paths.root}: trained on ranges of styles or commands; the robustness protocol needs "
                           "one style and one command (evaluate a fixed-style run)")
    jobs = _jobs(cfg, protocol)
    progress = Progress(len(jobs), unit="trials") if show_progress else None
    rows: list[dict[str, Any]] = []
    with one_torch_thread():
        for done, job in enumerate(jobs):
            rows += job(policy)
            if progress:
                progress.update(done + 1)
    if progress:
        progress.close()
    table = pd.DataFrame(rows, columns=COLUMNS)
    result = {**summarize(table, protocol), **provenance(source, PROTOCOL_OVERRIDES, cfg.dynamics.name)}
    folder = Path(out) if out is not None else results_folder(paths, [], checkpoint, source.path) if checkpoint else paths.eval
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / ROBUSTNESS_CSV, table.to_csv(index=False))
    write_atomic(folder / ROBUSTNESS_JSON, metrics.to_json(result))
    samples = f" at {source.timesteps:,} samples" if source.timesteps is not None else ""
    title = f"{paths.root.name}: {source.path.name}{samples}, on the nominal model"
    save_figure(figure(table, protocol, title), folder / ROBUSTNESS_FIGURE)
    return {**result, "folder": str(folder)}  # where it went, for the caller


Job = Callable[[BasePolicy], list[dict[str, Any]]]


def _jobs(cfg: Config, protocol: Protocol) -> list[Job]:
    """Every trial of the protocol, as functions of the policy that return their rows."""
    angles = [360.0 * k / protocol.directions for k in range(protocol.directions)]
    # Directions are from the walking direction, the command's; a command of 0 walks along x.
    heading = math.degrees(math.atan2(cfg.command.vy, cfg.command.vx)) if (cfg.command.vx or cfg.command.vy) else 0.0
    model = build_model(cfg.robot, cfg.sim)  # the disturbances change the data only: one model for all
    # Without a disturbance first: a policy that falls anyway fails every trial below by its own fall.
    jobs: list[Job] = [lambda policy: [{"test": "undisturbed", "value": 0.0, "direction_deg": 0.0, "phase": 0.0,
                                        "survived": disturbance_survived(cfg, model, policy, protocol, 0.0, _no_push)}]]
    for size in protocol.kick_sizes:
        for angle in angles:
            for phase in protocol.phases:
                jobs.append(lambda policy, size=size, angle=angle, phase=phase: [
                    {"test": "kick", "value": size, "direction_deg": angle, "phase": phase,
                     "survived": disturbance_survived(cfg, model, policy, protocol, phase, kick(size, heading + angle))}])
    for angle in angles:
        for phase in protocol.phases:
            jobs.append(lambda policy, angle=angle, phase=phase: _force_search(cfg, model, policy, protocol, angle, phase,
                                                                              heading))
    conditions = [("friction", value, {"friction": value}) for value in protocol.frictions]
    conditions += [("mass", value, {"mass_scale": value}) for value in protocol.mass_scales]
    conditions += [("latency", value, {"latency": value}) for value in protocol.latencies]
    conditions += [("noise", value, {"noise_level": value}) for value in protocol.noise_levels]
    for test, value, change in conditions:
        jobs.append(lambda policy, test=test, value=value, change=change: [
            {"test": test, "value": value, **walking(cfg, policy, protocol, **change)}])
    return jobs


def _no_push(env: SineGaitEnv, since: float) -> None:
    """The disturbance that does nothing: the undisturbed trial."""


def kick(size: float, angle_deg: float) -> Callable[[SineGaitEnv, float], None]:
    """A disturbance: at its first step, the pelvis's horizontal velocity changes by `size` m/s."""
    direction = np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])

    def apply(env: SineGaitEnv, since: float) -> None:
        if since == 0.0:
            env.data.qvel[env.layout.root_qvel.start:env.layout.root_qvel.start + 2] += size * direction
    return apply


def push(force: float, angle_deg: float, duration: float) -> Callable[[SineGaitEnv, float], None]:
    """A disturbance: a horizontal force (N) on the pelvis for `duration` s, then none."""
    direction = np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg)), 0.0])

    def apply(env: SineGaitEnv, since: float) -> None:
        env.data.xfrc_applied[env.layout.pelvis_body, :3] = force * direction if since < duration - 1e-9 else 0.0
    return apply


def disturbance_survived(cfg: Config, model: mujoco.MjModel, policy: BasePolicy, protocol: Protocol, phase: float,
                         disturbance: Callable[[SineGaitEnv, float], None]) -> bool:
    """Whether the robot has not fallen `protocol.wait` s after `disturbance` began, at the first
    control step after `protocol.settle` s at which the reference's phase has just passed `phase`."""
    env = SineGaitEnv(cfg, model=model)
    try:
        obs, _ = env.reset(seed=0)
        step_phase = 2 * math.pi * env.control_period / env.style.period
        started = None
        while started is None or env.time < started + protocol.wait - 1e-9:
            # the first step whose phase is at or just past `phase` (1e-9: the step exactly on it counts)
            if started is None and env.time >= protocol.settle and (env.phase - phase + 1e-9) % (2 * math.pi) < step_phase:
                started = env.time
            if started is not None:
                disturbance(env, env.time - started)
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, _, _ = env.step(action)
            if terminated:
                return False
        return True
    finally:
        env.close()


def _force_search(cfg: Config, model: mujoco.MjModel, policy: BasePolicy, protocol: Protocol, angle: float,
                  phase: float, heading: float) -> list[dict[str, Any]]:
    """Forces of `protocol.force_step`, twice that, ... held for `force_duration` (in whole control steps:
    0.21 s at 0.03 s), until one is not survived."""
    rows = []
    force = protocol.force_step
    while force <= protocol.force_limit + 1e-9:
        survived = disturbance_survived(cfg, model, policy, protocol, phase,
                                        push(force, heading + angle, protocol.force_duration))
        rows.append({"test": "force", "value": force, "direction_deg": angle, "phase": phase, "survived": survived})
        if not survived:
            break
        force += protocol.force_step
    return rows


def walking(cfg: Config, policy: BasePolicy, protocol: Protocol, friction: float | None = None,
            mass_scale: float = 1.0, latency: int = 0, noise_level: float = 0.0) -> dict[str, Any]:
    """One deterministic episode of `protocol.walk_seconds` under one change: `survived`, `walks`
    (criteria.walks) and `velocity_error`.

    Args:
        friction: every geom's sliding friction (MuJoCo takes the larger of a contact's two).
        mass_scale: every body's mass and inertia times this.
        latency: control steps between the policy's action and its PD targets (before the first
            action arrives, the nominal targets).
        noise_level: uniform noise on each observation channel, gaitlab.envs.dynamics.NOISE times this.
    """
    steps = round(protocol.walk_seconds / cfg.sim.control_period)
    env = SineGaitEnv(config_module.from_container(config_module.to_container(cfg), [f"task.episode_steps={steps}"]))
    if friction is not None:
        env.model.geom_friction[:, 0] = friction
    env.model.body_mass[:] *= mass_scale
    env.model.body_inertia[:] *= mass_scale
    mujoco.mj_setConst(env.model, env.data)
    amplitude = noise_level * noise_amplitudes(env.layout, env.observation_space.shape[0])
    rng = np.random.default_rng(0)
    queue = [np.zeros(env.action_space.shape)] * latency
    records = []
    try:
        obs, _ = env.reset(seed=0)
        done = False
        while not done:
            action, _ = policy.predict(obs + rng.uniform(-1, 1, obs.shape) * amplitude, deterministic=True)
            queue.append(action)
            obs, _, terminated, truncated, info = env.step(queue.pop(0))
            done = terminated or truncated
            records.append({"episode": 0, **step_record(env, info)})
    finally:
        env.close()
    result = metrics.summarize(pd.DataFrame(records, columns=list(STEP_COLUMNS)))
    return {"survived": result["episodes"][0]["survival_steps"] >= steps,
            "walks": criteria.walks(result, steps), "velocity_error": result["mean"]["velocity_error"]}


def summarize(table: pd.DataFrame, protocol: Protocol) -> dict[str, Any]:
    """robustness.json: per direction the largest kick (m/s) and force (N) survived at every phase
    (0: not even the smallest), the share of kicks survived per size, and per condition value
    whether it walked."""
    kicks, forces = table[table.test == "kick"], table[table.test == "force"]
    by_direction: dict[str, dict[str, float]] = {}
    for angle, group in kicks.groupby("direction_deg"):
        survived = group.groupby("value").survived.all()
        held = [size for size in sorted(survived.index) if survived.loc[:size].all()]
        by_direction[f"{angle:g}"] = {"kick": max(held, default=0.0)}
    for angle, group in forces.groupby("direction_deg"):
        largest = [max(trials[trials.survived.astype(bool)].value, default=0.0) for _, trials in group.groupby("phase")]
        by_direction.setdefault(f"{angle:g}", {})["force"] = float(min(largest))
    conditions = {test: {f"{value:g}": bool(walks) for value, walks in zip(group.value, group.walks)}
                  for test, group in table[table.test.isin(["friction", "mass", "latency", "noise"])].groupby("test")}
    undisturbed = table[table.test == "undisturbed"]
    return {"undisturbed": bool(undisturbed.survived.all()) if len(undisturbed) else None, "by_direction": by_direction,
            "kick_survival": {f"{size:g}": float(group.survived.mean()) for size, group in kicks.groupby("value")},
            "walks": conditions, "protocol": protocol.__dict__}


UNITS = {"friction": "friction", "mass": "x mass", "latency": "control steps of latency",
         "noise": "x legged_gym's sensor noise"}


def summary_lines(summary: dict[str, Any]) -> list[str]:
    """robustness.json in a few lines: the kicks survived per size, the largest kick and force per
    direction (at every phase; "none": not even the smallest), and where it walks."""
    def largest(value: float, digits: int) -> str:
        return f"{'none' if value == 0 else f'{value:.{digits}f}':>6}"

    directions, protocol = summary["by_direction"], summary["protocol"]
    trials = protocol["directions"] * len(protocol["phases"])  # kicks of one size
    lines = ["kicks survived   " + ", ".join(f"{size} m/s {round(share * trials)} of {trials}"
                                            for size, share in summary["kick_survival"].items()),
             "direction (deg)  " + " ".join(f"{angle:>6}" for angle in directions),
             "largest kick m/s " + " ".join(largest(d.get("kick", float("nan")), 1) for d in directions.values()),
             "largest force N  " + " ".join(largest(d.get("force", float("nan")), 0) for d in directions.values())]
    if summary.get("undisturbed") is False:
        lines.insert(0, f"falls undisturbed within {protocol['settle'] + protocol['wait']:g} s: every kick and force "
                        "trial below ends in that fall, not by its disturbance")
    for test, values in summary["walks"].items():
        lines.append(f"walks at {UNITS.get(test, test)}: "
                     + ", ".join(f"{value} {'yes' if walks else 'no'}" for value, walks in values.items()))
    return lines


def figure(table: pd.DataFrame, protocol: Protocol, title: str = ""):
    """(a) the share of kicks survived (over the phases) by direction and size; (b) the largest force
    survived at every phase, by direction; `title` above both (the policy tested)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), layout="constrained")
    heat, bars = fig.subplots(1, 2)
    kicks = table[table.test == "kick"]
    share = kicks.pivot_table(index="value", columns="direction_deg", values="survived", aggfunc="mean")
    image = heat.imshow(share.to_numpy(dtype=float), vmin=0, vmax=1, cmap="viridis", aspect="auto", origin="lower")
    heat.set(xticks=range(share.shape[1]), xticklabels=[f"{a:g}" for a in share.columns], yticks=range(share.shape[0]),
             yticklabels=[f"{v:g}" for v in share.index], xlabel="kick direction (deg from the walking direction)",
             ylabel="kick (m/s)", title="(a) kicks survived (share of phases)")
    fig.colorbar(image, ax=heat)
    summary = summarize(table, protocol)["by_direction"]
    angles = sorted(summary, key=float)
    bars.bar([float(a) for a in angles], [summary[a].get("force", 0.0) for a in angles], width=30)
    bars.set(xlabel="push direction (deg from the walking direction)", ylabel="largest force survived (N, 0.2 s)", xticks=[float(a) for a in angles],
             title="(b) held pelvis force survived at every phase")
    if title:
        fig.suptitle(title)
    return fig
