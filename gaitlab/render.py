"""Video and snapshots of an evaluation episode, through MuJoCo's offscreen renderer (Fig. 6-7).

MuJoCo picks its OpenGL backend once, when it is first imported, from MUJOCO_GL. `render` sets
MUJOCO_GL=osmesa (software rendering, no display needed) when it is unset and there is no
display. A process that has imported MuJoCo already cannot change its backend, so there the
rendering runs in a fresh Python process (``python -m gaitlab.render``) that gets the setting.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.figure import Figure

import gaitlab
from gaitlab import config as config_module
from gaitlab import errors, metrics, rollout_config
from gaitlab.config import override_key
from gaitlab.errors import GaitlabError
from gaitlab.figures import save_figure
from gaitlab.progress import Progress
from gaitlab.runs import open_run, write_atomic
from gaitlab.schema import COMMAND_KEYS, STYLE_KEYS, Config, is_range

VIDEO_FILE = "episode.mp4"
SNAPSHOT_PREFIX = "left_foot_peak"
MAX_SNAPSHOTS = 4
STRIP_STEM = "snapshots_strip"
ASKED_COLUMNS = (*metrics.STYLE_COLUMNS, *metrics.COMMAND_COLUMNS)  # of a steps row


def render(
    run: Path | str,
    seed: int = 0,
    overrides: list[str] | tuple[str, ...] = (),
    out: Path | str | None = None,
    schedule: Sequence[tuple[float, Sequence[str]]] = (),
) -> list[Path]:
    """Renders one deterministic evaluation episode of a run's policy.

    Writes an MP4 at the control rate (1 / 0.03 s) and PNG snapshots at the moments the left foot
    is highest: the peaks of its MAX_SNAPSHOTS highest complete swings (gaitlab.metrics.swings),
    or the episode's highest moment when it has none; with a schedule, one snapshot per part of
    the episode (from the start, then from each switch) instead. STRIP_STEM.png/.pdf puts the
    snapshots side by side, each titled with its time, style and command. The video leaves out floor reflections and
    shadows, which triple the cost of a software-rendered frame; the snapshots keep them.

    Args:
        run: the run folder.
        seed: the env's reset seed (evaluation episode `seed` of gaitlab.evaluate).
        overrides: ``key=value`` or ``group=option`` changes to the run's config, e.g.
            ``task.episode_steps=200`` for a shorter video.
        out: the folder to write; RUN/render by default.
        schedule: (seconds, overrides) pairs: from that time in the episode on, the style and
            command are the run's config's with `overrides`, then each switch's overrides so far
            applied in turn, e.g. ``[(6.0, ["style.clearance=0.2"])]``; for a conditioned run, one
            policy walking several styles in turn.

    Returns:
        The video's path, then the snapshots'.

    Raises:
        RunFolderError: no such run, or no model in it yet.
        GaitlabError: MuJoCo found no OpenGL context, or the child process failed.
    """
    open_run(run)  # a missing run and an override that changes nothing are reported here, before any child process starts
    rollout_config.check_overrides(list(overrides))  # --at's own keys: _switches
    schedule = [(float(time), list(keys)) for time, keys in schedule]
    if "mujoco" in sys.modules:
        return _render_in_child(run, seed, overrides, out, schedule)
    os.environ.update(gl_environment())
    return _render_here(run, seed, overrides, out, schedule)


def parse_at(text: str) -> tuple[float, list[str]]:
    """``"6:style.clearance=0.2,style.period=0.72"`` -> ``(6.0, ["style.clearance=0.2", "style.period=0.72"])``:
    the `schedule` entry of one ``--at``."""
    seconds, _, overrides = text.partition(":")
    try:
        time = float(seconds)
    except ValueError:
        time = math.nan
    keys = [o for o in overrides.split(",") if o]
    if not (math.isfinite(time) and time >= 0) or not keys or any("=" not in o for o in keys):
        raise GaitlabError(f"--at {text!r}: write SECONDS:KEY=VALUE[,KEY=VALUE...], e.g. 6:style.clearance=0.2")
    return time, keys


def gl_environment() -> dict[str, str]:
    """MUJOCO_GL for headless rendering: osmesa on Linux with neither MUJOCO_GL nor a display set."""
    if "MUJOCO_GL" in os.environ or os.environ.get("DISPLAY") or not sys.platform.startswith("linux"):
        return {}
    return {"MUJOCO_GL": "osmesa"}


def snapshot_steps(height: np.ndarray, contact: np.ndarray, limit: int = MAX_SNAPSHOTS) -> list[int]:
    """Step indices of the snapshots of one foot, in time order.

    Args:
        height: (n,) foot heights (m).
        contact: (n,) foot contacts.
        limit: at most this many.

    Returns:
        The peak step of each of the `limit` highest complete swings; without a complete swing,
        the highest step of all (none for an empty trace).
    """
    height = np.asarray(height)
    peaks = [s.start + int(np.argmax(height[s])) for s in metrics.swings(contact, height)]
    if not peaks:
        return [int(np.argmax(height))] if height.size else []
    return sorted(sorted(peaks, key=lambda step: height[step], reverse=True)[:limit])


def scheduled_snapshot_steps(height: np.ndarray, contact: np.ndarray, starts: Sequence[int]) -> list[int]:
    """One snapshot step per part of a scheduled episode, the parts beginning at `starts` (steps):
    the peak of each part's highest complete swing (its highest step without one)."""
    height, contact = np.asarray(height), np.asarray(contact)
    bounds = [*starts, height.size]
    return [int(begin + step) for begin, end in zip(bounds, bounds[1:])
            for step in snapshot_steps(height[begin:end], contact[begin:end], limit=1)]


# --- in this process ------------------------------------------------------------------------------


def _render_here(run: Path | str, seed: int, overrides: Sequence[str], out: Path | str | None,
                 schedule: Sequence[tuple[float, Sequence[str]]]) -> list[Path]:
    # Imports MuJoCo, so only after MUJOCO_GL is settled.
    from gaitlab.policies import check_fits, load

    paths = open_run(run)
    overrides = rollout_config.as_deployed(overrides)
    cfg = config_module.load(paths.config, overrides, allow_groups=True)
    switches, warnings = _switches(paths.config, cfg, overrides, schedule)
    policy, _ = load(paths.root, cfg.train.device)
    check_fits(policy, cfg)  # a policy that cannot run is one error, before any warning
    for line in warnings:
        print(f"gaitlab: warning: {line}", file=sys.stderr)
    folder = Path(out) if out is not None else paths.render
    folder.mkdir(parents=True, exist_ok=True)
    env = gaitlab.make_env(cfg)
    from gaitlab.envs.renderer import open_renderer

    renderer = open_renderer(env.model)
    try:
        video = folder / VIDEO_FILE
        rows, poses = _write_video(env, policy, seed, switches, renderer, video, fps=1.0 / cfg.sim.control_period)
        steps = _snapshot_steps(rows, switches)
        snapshots = _write_snapshots(env, renderer, rows, poses, steps, folder)
    finally:
        renderer.close()
        env.close()
    titles = [snapshot_title(rows[step]) for step in steps]
    return [video, *snapshots, *save_snapshot_strip(snapshots, titles, folder / STRIP_STEM)]


def snapshot_title(row: dict[str, Any]) -> str:
    """What a steps row asked for, as a strip panel's title: time, style and command."""
    # three significant digits: a small robot's 0.0537 m clearance and 0.562 s period read as asked
    return (f"t = {row['t']:.2f} s: clearance {row['style_clearance']:.3g} m\n"
            f"Δh/h {row['style_double_support_ratio']:.3g}, T {row['style_period']:.3g} s, "
            f"v ({row['command_vx']:.3g}, {row['command_vy']:.3g}) m/s")


def _switches(config_path: Path, cfg: Config, overrides: list[str],
              schedule) -> tuple[list[tuple[float, dict[str, float]]], list[str]]:
    """The values each switch of `schedule` sets, checked (e.g. against a conditioned run's ranges)
    before minutes of rendering, and the warnings to give: what the overrides and each switch ask of
    the policy beyond its training, as gaitlab eval says it, each once. Switches add up: a key keeps
    its value until a later switch changes it."""
    if schedule and cfg.task.resample_every:
        raise GaitlabError("--at and task.resample_every both change the style during an episode; "
                           "set task.resample_every=null to follow the schedule")
    from gaitlab.evaluate import untrained_values  # MuJoCo: only once MUJOCO_GL is settled, as here

    trained = config_module.load(config_path)
    said = untrained_values(trained, cfg)
    warnings = list(said)
    allowed = {f"style.{key}" for key in STYLE_KEYS} | {f"command.{key}" for key in COMMAND_KEYS}
    duration = cfg.task.episode_steps * cfg.sim.control_period
    switches, named = [], []
    for time, keys in sorted(schedule, key=lambda entry: entry[0]):
        where = f"--at {time:g}:{','.join(keys)}"
        if any(override_key(o) not in allowed for o in keys):
            raise GaitlabError(f"{where}: only {', '.join(sorted(allowed))} can change during an episode")
        if time >= duration:
            raise GaitlabError(f"{where}: the episode ends at {duration:g} s (task.episode_steps); switch earlier")
        named += keys
        at = config_module.load(config_path, [*overrides, *named], allow_groups=True)
        values = {key: getattr(getattr(at, key.split(".")[0]), key.split(".")[1])
                  for key in dict.fromkeys(override_key(o) for o in keys)}
        if any(is_range(value) for value in values.values()):
            raise GaitlabError(f"{where}: a switch sets numbers, not ranges")
        for line in untrained_values(trained, at, only=list(values)):
            if line not in said:
                said.append(line)
                warnings.append(f"{where}: {line}")
        switches.append((time, values))
    return switches, warnings


def _frame(renderer, env, shadows_and_reflections: bool) -> np.ndarray:
    import mujoco

    renderer.update_scene(env.data, env.tracking_camera())
    for flag in (mujoco.mjtRndFlag.mjRND_REFLECTION, mujoco.mjtRndFlag.mjRND_SHADOW):
        renderer.scene.flags[flag] = shadows_and_reflections
    return renderer.render()


def _write_video(env, policy, seed: int, switches, renderer, path: Path,
                 fps: float) -> tuple[list[dict], list[np.ndarray]]:
    """Streams the episode's frames into an MP4 (moved into place when complete); returns its steps rows and poses."""
    import imageio.v2 as imageio

    from gaitlab.evaluate import episode_records

    partial = path.with_name(f".{path.stem}.partial{path.suffix}")
    rows, poses = [], []
    progress = Progress(env.config.task.episode_steps, unit="frames")
    writer = imageio.get_writer(partial, format="FFMPEG", fps=fps, codec="libx264", macro_block_size=16,
                                ffmpeg_log_level="error")
    try:
        for row in episode_records(env, policy, seed, switches):
            writer.append_data(_frame(renderer, env, shadows_and_reflections=False))
            rows.append(row)
            poses.append(env.data.qpos.copy())
            progress.update(len(rows))
    except BaseException:
        writer.close()
        partial.unlink(missing_ok=True)
        raise
    finally:
        progress.close()
    writer.close()
    os.replace(partial, path)
    return rows, poses


def _snapshot_steps(rows: list[dict], switches) -> list[int]:
    height = np.array([row["h_foot_left"] for row in rows])
    contact = np.array([row["contact_left"] for row in rows], dtype=bool)
    if not switches:
        return snapshot_steps(height, contact)
    # A part begins at the first row stepped with a new style or command (a switch applies before
    # the step after its time, and one that changes nothing begins no part).
    asked = [tuple(row[column] for column in ASKED_COLUMNS) for row in rows]
    starts = [step for step in range(len(rows)) if step == 0 or asked[step] != asked[step - 1]]
    return scheduled_snapshot_steps(height, contact, starts)


def _write_snapshots(env, renderer, rows: list[dict], poses: list[np.ndarray], steps: list[int],
                     folder: Path) -> list[Path]:
    import imageio.v3 as iio
    import mujoco

    for stale in [*folder.glob(f"{SNAPSHOT_PREFIX}_*.png"), *folder.glob(f"{STRIP_STEM}.*")]:  # from an earlier rendering
        stale.unlink()
    written = []
    for step in steps:
        env.data.qpos[:] = poses[step]
        mujoco.mj_forward(env.model, env.data)
        path = folder / f"{SNAPSHOT_PREFIX}_t{rows[step]['t']:.2f}s.png"
        frame = _frame(renderer, env, shadows_and_reflections=True)
        write_atomic(path, iio.imwrite("<bytes>", frame, extension=".png"))
        written.append(path)
    return written


# --- in a child process ---------------------------------------------------------------------------


def _render_in_child(run: Path | str, seed: int, overrides, out: Path | str | None, schedule) -> list[Path]:
    request = {"run": str(run), "seed": seed, "overrides": list(overrides), "out": None if out is None else str(out),
               "schedule": schedule}
    # The child imports this gaitlab even when it is not installed, only on sys.path.
    source = str(Path(gaitlab.__file__).resolve().parents[1])
    python_path = os.pathsep.join(filter(None, [source, os.environ.get("PYTHONPATH")]))
    env = {**os.environ, **gl_environment(), "PYTHONPATH": python_path}
    # stderr passes through (progress, tracebacks); stdout carries the answer as one JSON line.
    done = subprocess.run([sys.executable, "-m", "gaitlab.render", json.dumps(request)], env=env,
                          stdout=subprocess.PIPE, text=True)
    answer = _last_json_line(done.stdout)
    if done.returncode == 0 and "files" in answer:
        return [Path(path) for path in answer["files"]]
    if "error" in answer:
        raise getattr(errors, answer.get("type", ""), GaitlabError)(answer["error"])
    raise GaitlabError(f"rendering failed in a child process (exit code {done.returncode}); its messages are above")


def _last_json_line(text: str) -> dict[str, Any]:
    for line in reversed(text.strip().splitlines()):
        try:
            answer = json.loads(line)
        except ValueError:
            continue
        if isinstance(answer, dict):
            return answer
    return {}


def _child_main(request: str) -> int:
    """``python -m gaitlab.render REQUEST``: renders in this fresh process and answers on stdout."""
    args = json.loads(request)
    os.environ.update(gl_environment())
    try:
        files = _render_here(args["run"], args["seed"], args["overrides"], args["out"], args["schedule"])
    except GaitlabError as error:
        print(json.dumps({"error": str(error), "type": type(error).__name__}))
        return 2
    print(json.dumps({"files": [str(path) for path in files]}))
    return 0


def save_snapshot_strip(snapshots: Sequence[Path], titles: Sequence[str], stem: Path) -> list[Path]:
    """Rendered snapshots side by side, one titled panel each."""
    import imageio.v3 as iio

    images = [iio.imread(snapshot) for snapshot in snapshots]
    height, width = images[0].shape[:2]
    fig = Figure(figsize=(3.2 * len(images), 3.2 * height / width + 0.5), layout="constrained")  # + titles
    for axis, image, title in zip(fig.subplots(1, len(images), squeeze=False)[0], images, titles):
        axis.imshow(image)
        axis.set_axis_off()
        axis.set_title(title, fontsize=9)
    return save_figure(fig, stem)


if __name__ == "__main__":
    sys.exit(_child_main(sys.argv[1]))
