"""The `gaitlab` command: thin wrappers over the library, one call each."""

from __future__ import annotations

import json
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Iterator, Optional

import typer

from gaitlab.config import default_options, group_options
from gaitlab.errors import GaitlabError
from gaitlab.schema import GROUPS

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    help="Learn bipedal gaits with custom styles from sine-wave references (MuJoCo, PPO).",
)


def _print_version(asked: bool) -> None:
    if asked:
        from gaitlab.runs import code_version  # light: no torch or MuJoCo to print a version

        print(f"gaitlab {code_version()}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option(
        "--version", callback=_print_version, is_eager=True,
        help="Print gaitlab's version (with its git commit in a checkout) and exit.")] = False) -> None:
    """Learn bipedal gaits with custom styles from sine-wave references (MuJoCo, PPO)."""
    _check_gl_backend()


def _check_gl_backend() -> None:
    """MuJoCo refuses an unknown MUJOCO_GL with a traceback when it is first imported: one line instead."""
    try:
        import mujoco  # noqa: F401
    except RuntimeError as error:
        if "MUJOCO_GL" not in str(error):
            raise
        print(f"gaitlab: error: {error}; set MUJOCO_GL=osmesa or egl on a machine without a display, glfw (or "
              "unset) on one with a display", file=sys.stderr)
        raise typer.Exit(2) from None


def _groups_help() -> str:
    defaults = default_options()
    lines = [f"{group}: {', '.join(o + ' (default)' if o == defaults.get(group) else o for o in group_options(group))}"
             for group in GROUPS]
    return ("Config groups and their options (pick one with GROUP=OPTION; any field with "
            "GROUP.FIELD=VALUE, e.g. style.clearance=0.16 command.vx=0.3 train.seed=1):\n\n" + "\n\n".join(lines)
            + "\n\nStyle and command options are Cassie's; on another robot they are scaled to its legs "
            "(robot=berkeley_humanoid style=paper is the paper's style at the Berkeley Humanoid's size; "
            "docs/robots.md). Values given as style.KEY=VALUE or command.KEY=VALUE are taken as they are, "
            "in m, s and m/s. dynamics=randomized draws friction, masses, damping, gains, encoder offsets, "
            "latency and sensor noise per episode and pushes the pelvis (docs/robustness.md). The ablation "
            "options are single runs; a study of them with several seeds is gaitlab sweep ablation=NAME.")


Overrides = Annotated[
    Optional[list[str]],
    typer.Argument(help="Hydra overrides: GROUP=OPTION or KEY=VALUE.", show_default=False),
]


@contextmanager
def _reported_errors() -> Iterator[None]:
    """User errors become one line on stderr and exit code 2; interruptions exit 130."""
    from gaitlab.errors import Interrupted, RunFailed

    try:
        yield
    except Interrupted as error:
        print(f"gaitlab: {error}", file=sys.stderr)
        raise typer.Exit(130) from None
    except KeyboardInterrupt:  # a command without an interruption of its own (training and studies have one)
        print("gaitlab: interrupted", file=sys.stderr)
        raise typer.Exit(130) from None
    except RunFailed as error:
        print(f"gaitlab: {error}", file=sys.stderr)
        raise typer.Exit(1) from None
    except GaitlabError as error:
        print(f"gaitlab: error: {error}", file=sys.stderr)
        raise typer.Exit(2) from None


def _split_resume(overrides: list[str]) -> tuple[Optional[str], list[str]]:
    resume = [o.split("=", 1)[1] for o in overrides if o.startswith("resume=")]
    rest = [o for o in overrides if not o.startswith("resume=")]
    if len(resume) > 1 or resume and not resume[0]:
        raise GaitlabError("resume= given more than once" if len(resume) > 1 else "resume= needs a run folder or a checkpoint")
    return (resume[0] if resume else None), rest


@app.command(epilog=_groups_help())
def train(
    overrides: Overrides = None,
    dry_run: Annotated[bool, typer.Option(help="Print the resolved config (as the run's config.yaml would hold "
                                               "it; with resume=, the one it would go on with) and create "
                                               "nothing.")] = False,
) -> None:
    """Train one PPO policy; the run folder goes to <run.root>/<name>/ (run.root=runs by default).

    resume=RUN continues an interrupted run from its last checkpoint, or a finished one given a larger
    train.total_timesteps=... (train.* overrides apply). resume=RUN/checkpoints/step_N.zip starts a new run
    (run.name=..., default RUN-from-N) from that checkpoint with the overrides, e.g.
    ppo.desired_kl=0.01, and leaves RUN as it was.
    """
    with _reported_errors():
        from gaitlab import resume as resuming
        from gaitlab import train as training
        from gaitlab.config import compose, to_yaml

        resume, rest = _split_resume(overrides or [])
        if dry_run:
            cfg = resuming.planned_config(resume, rest) if resume else compose(rest)
            training.check_can_train(cfg)  # a new run's (planned_config has checked a resume's)
            folder = (Path(resume) if resume and Path(resume).suffix != ".zip"  # a resume writes where the run is
                      else Path(cfg.run.root) / (cfg.run.name or training.run_name(cfg)))  # a new name ends in the time
            print(f"{to_yaml(cfg)}# the run's folder: {folder}")
            return
        if resume is None:
            run = training.train(compose(rest))
        elif Path(resume).suffix == ".zip":
            run = resuming.branch(resume, rest)
        else:
            run = resuming.resume(resume, rest)
    _print_final_evaluation(run)
    print(run.root)


def _print_final_evaluation(run) -> None:
    """The metrics of the evaluation that training ends with (train.eval_episodes), if it ran."""
    from gaitlab.runs import read_status

    path = run.eval / "metrics.json"
    metrics = json.loads(path.read_text()) if path.is_file() else {}
    if metrics.get("model", {}).get("timesteps") == read_status(run).get("timesteps"):
        on = f" on dynamics={metrics['dynamics']}" if "dynamics" in metrics else ""  # older metrics.json: unnamed
        print(f"final policy, {_count(len(metrics['episodes']), 'deterministic episode')}{on} ({path}):\n"
              f"{_metrics_table(metrics)}", file=sys.stderr)


# --- eval / plot / render (evaluation and figures) ----------------------------------------------


RunFolder = Annotated[Path, typer.Argument(help="A run folder (holding config.yaml).", show_default=False)]
RunOverrides = Annotated[
    Optional[list[str]],
    typer.Argument(help="Changes to the run's config: KEY=VALUE or GROUP=OPTION, e.g. command=lateral "
                        "task.episode_steps=300. A style or command option is at the run's robot's size "
                        "(docs/robots.md).", show_default=False),
]


@app.command("eval")
def evaluate_run(
    run: RunFolder,
    overrides: RunOverrides = None,
    episodes: Annotated[Optional[int], typer.Option(
        min=1, help="Deterministic episodes (per point with --grid or --off-grid); episode i resets with seed i. "
                    "Default: 10, with --grid or --off-grid 3.", show_default=False)] = None,
    out: Annotated[Optional[Path], typer.Option(help="Folder to write. Default: RUN/eval, or RUN/eval/<overrides> "
                                                     "with overrides.", show_default=False)] = None,
    checkpoint: Annotated[Optional[Path], typer.Option(
        help="Evaluate this model file (e.g. RUN/checkpoints/step_N.zip) with the run's config.",
        show_default=False)] = None,
    grid: Annotated[bool, typer.Option(
        "--grid", help="Evaluate a conditioned run over a grid of styles x the paper's commands, within its "
                       "ranges, into grid.csv (gaitlab plot RUN draws its style map).")] = False,
    off_grid: Annotated[Optional[int], typer.Option(
        "--off-grid", min=1, metavar="N",
        help="Like --grid, at N points drawn uniformly from the run's ranges (seed 0) instead of the grid; "
             "default folder RUN/eval/off_grid.", show_default=False)] = None,
    robustness: Annotated[bool, typer.Option(
        "--robustness", help="Run the fixed robustness protocol instead, on the nominal model (kicks and held "
                             "pelvis forces in 8 directions, friction, mass, latency, sensor noise; "
                             "docs/robustness.md; 1-4 min) into robustness.csv, robustness.json and a figure in "
                             "RUN/eval (or --out); with --checkpoint on that model file.")] = False,
) -> None:
    """Evaluate a run's policy (model.zip, else its newest checkpoint, else best/) in deterministic episodes.

    Writes steps.parquet (one row per control step: phase, reference and foot heights, foot
    velocities and contacts, pelvis position and velocity, command, asked style) and metrics.json
    (style metrics per episode and their means) to RUN/eval/, prints the means on stderr and the
    folder. A run trained on ranges (style=range, command=range) is evaluated at one point by
    fixing its values, e.g. style.clearance=0.15 style.double_support_ratio=0.25 style.period=0.78
    command.vx=0.3 command.vy=0.1; a value outside the trained range is refused. Episodes run on the
    nominal model, as the evaluations during training, also for a dynamics=randomized run; give
    dynamics=randomized to evaluate on its randomized physics.
    """
    with _reported_errors():
        from gaitlab.evaluate import evaluate, results_folder
        from gaitlab.runs import RunPaths

        if robustness:
            given = [name for name, value in (("--grid", grid), ("--off-grid", off_grid), ("--episodes", episodes),
                                              ("overrides", overrides)) if value]
            if given:
                raise GaitlabError(f"--robustness runs its fixed protocol with the run's config; leave out "
                                   f"{' and '.join(given)} (--out and --checkpoint may go with it)")
            from gaitlab import robustness as robustness_module

            summary = robustness_module.report(run, out=out, checkpoint=checkpoint)
            model = summary["model"]
            print(f"tested {model['path']} ({model['timesteps']} samples) on dynamics={summary['dynamics']}", file=sys.stderr)
            for line in robustness_module.summary_lines(summary):
                print(line, file=sys.stderr)
            print(summary["folder"])
            return
        if grid or off_grid:
            if grid and off_grid:
                raise GaitlabError("--grid and --off-grid each choose the points; give one")
            from gaitlab.grid import evaluate_grid

            measured = evaluate_grid(run, episodes or 3, out, checkpoint, off_grid, overrides or [])
            walking = f"{int(measured.table.walks.sum())} of {len(measured.table)} points walk"
            for line in [walking, *measured.goals]:
                print(line, file=sys.stderr)
            print(measured.path)
            return
        episodes = episodes or 10
        result = evaluate(run, episodes, overrides or [], out, checkpoint)
    model = result["model"]
    print(f"evaluated {model['path']} ({model['timesteps']} samples, sha256 {model['sha256'][:12]}…) in "
          f"{_count(episodes, 'episode')} on dynamics={result['dynamics']}"
          f"{', with ' + ' '.join(result['overrides']) if result['overrides'] else ''}, "
          f"by gaitlab {result['gaitlab']}", file=sys.stderr)
    print(_metrics_table(result), file=sys.stderr)
    print(out if out is not None else results_folder(RunPaths(run), result["overrides"], checkpoint, Path(model["path"])))


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}{'' if number == 1 else 's'}"


def _metrics_table(result: dict) -> str:
    """`name  value  (reference value)` lines of an evaluation's mean metrics (nan where no episode
    defines one), then its verdict where metrics.json records one."""
    def number(value) -> float:  # metrics.json holds a NaN as null
        return float("nan") if value is None else value

    mean = result["mean"]
    width = max((len(key) for key in mean if not key.endswith("_target")), default=0)
    lines = []
    for key, value in mean.items():
        if not key.endswith("_target"):
            target = f"  (reference {number(mean[key + '_target']):.4g})" if key + "_target" in mean else ""
            lines.append(f"{key:<{width}} {number(value):.4g}{target}")
    if "verdict" in result:
        lines.append(f"=> {result['verdict']}")
    return "\n".join(lines)


@app.command()
def ship(
    run: RunFolder,
    target: Annotated[Path, typer.Argument(help="The folder to create, e.g. assets/policies/NAME.",
                                           show_default=False)],
    model: Annotated[Optional[Path], typer.Option(
        help="Ship this model file of the run instead of best/ (e.g. RUN/model.zip, or a checkpoint that "
             "an evaluation of your own chose, e.g. with --grid); shipped.json names it.",
        show_default=False)] = None,
    force: Annotated[bool, typer.Option("--force", help="Ship a policy that never walked (refused otherwise).")] = False,
) -> None:
    """Copy a run's best policy (RUN/best/) into a folder of its own: the policy alone, its config,
    its history and the run's logs up to it. `gaitlab eval TARGET` then measures it; prints the folder."""
    with _reported_errors():
        from gaitlab.policies import ship as ship_policy

        shipped = ship_policy(run, target, model, force)
    print(shipped.root)


@app.command()
def plot(
    path: Annotated[Path, typer.Argument(help="A run folder, a study folder (gaitlab sweep) or a folder holding "
                                              "runs and studies.", show_default=False)],
    out: Annotated[Optional[Path], typer.Option(help="Folder to write. Default: PATH/plots.",
                                                show_default=False)] = None,
) -> None:
    """Draw the paper's figures from runs, as PNG and PDF, and a summary table of the style metrics.

    Reference curves (Fig. 3), learning curves (Fig. 4, or Fig. 11 for ablations), pelvis paths
    (Fig. 5) and foot heights (Fig. 8-10), plus summary.md and summary.csv (one row per run).
    Runs that differ only in train.seed are one line with a band; pelvis paths and foot heights
    need `gaitlab eval`. A conditioned run with `gaitlab eval RUN --grid` gets its style map
    (style_map.png/.pdf/.md: asked vs measured over the grid, and the any-style goals); beside
    evaluated fixed-style runs at grid points, style_comparison.md/.csv compares them there.
    Each study under PATH gets its own subfolder. Prints the folders written.
    """
    with _reported_errors():
        from gaitlab.plots import plot_path

        files = plot_path(path, out)
    for folder in sorted({file.parent for file in files}):
        print(folder)


@app.command()
def render(
    run: RunFolder,
    overrides: RunOverrides = None,
    seed: Annotated[int, typer.Option(min=0, help="Reset seed: the same episode as gaitlab eval's episode SEED.")] = 0,
    out: Annotated[Optional[Path], typer.Option(help="Folder to write. Default: RUN/render.",
                                                show_default=False)] = None,
    at: Annotated[Optional[list[str]], typer.Option(
        "--at", metavar="SECONDS:KEY=VALUE[,KEY=VALUE]",
        help="From SECONDS into the episode on, these style.* / command.* values (repeatable), e.g. "
             "--at 6:style.clearance=0.2,style.period=0.72: one conditioned policy in several styles in turn.",
        show_default=False)] = None,
) -> None:
    """Render an evaluation episode: an MP4 and PNG snapshots at the left foot's highest moments (Fig. 6-7).

    Without a display, MuJoCo renders on the CPU with OSMesa (MUJOCO_GL=osmesa when neither
    MUJOCO_GL nor DISPLAY is set), about 0.2 s per frame: an 18 s episode takes minutes;
    task.episode_steps=N shortens it. Prints the files written.
    """
    with _reported_errors():
        from gaitlab.render import parse_at
        from gaitlab.render import render as render_episode

        files = render_episode(run, seed, overrides or [], out, [parse_at(entry) for entry in at or []])
    for file in files:
        print(file)


# --- sweep (studies) ------------------------------------------------------------------------------


def _studies_help() -> str:
    from gaitlab.studies import available_studies, load_study

    lines = [f"{spec}: {load_study(spec).description}" for spec in available_studies()]
    return "Studies (sweeps/KIND/NAME.yaml):\n\n" + "\n\n".join(lines)


@app.command(epilog=_studies_help())
def sweep(
    args: Annotated[list[str], typer.Argument(
        help="KIND=NAME of the study, then overrides for every run (GROUP=OPTION or KEY=VALUE), "
             "seeds=N (seeds 0..N-1), resume=STUDY_FOLDER, reuse=RUN (a finished run that is one of the jobs; "
             "repeatable) and run.root=DIR (where the study folder goes, default runs/).", show_default=False)],
    launcher: Annotated[str, typer.Option(
        help="parallel (local processes, one core each, as many at once as there are cores) | local (one job "
             "at a time, here, all cores) | submitit-local | slurm.")] = "parallel",
    threads_per_job: Annotated[Optional[int], typer.Option(
        help="train.threads and train.torch_threads of each job (SLURM: cpus-per-task); parallel runs "
             "cores // this many jobs at once. Default: local all cores, slurm 4, others 1.",
        show_default=False)] = None,
    dry_run: Annotated[bool, typer.Option(help="Print the jobs and their estimated cost; run nothing.")] = False,
    samples_per_second: Annotated[Optional[float], typer.Option(
        min=1.0, help="Training rate for --dry-run's estimate. Default: the rates measured in docs/studies.md.",
        show_default=False)] = None,
    partition: Annotated[Optional[str], typer.Option(help="SLURM partition.", show_default=False)] = None,
    time_min: Annotated[Optional[int], typer.Option(
        "--time", help="Time limit of each submitit job (min), default 24 h; on SLURM a job that reaches it "
                       "is requeued and resumed.", show_default=False)] = None,
    slurm: Annotated[Optional[list[str]], typer.Option(
        help="Extra SLURM parameter for submitit as KEY=VALUE (repeatable), e.g. account=abc, mem=8G, "
             "array_parallelism=8.", show_default=False)] = None,
) -> None:
    """Run a study: every variant x seed as a training run in one folder runs/<kind>-<name>-<time>/,
    with study.yaml and jobs.csv (docs/studies.md).

    Example: gaitlab sweep ablation=normalization train.total_timesteps=4096 seeds=2
    """
    with _reported_errors():
        from gaitlab import sweep as sweeping
        from gaitlab.launchers import LaunchOptions

        options = LaunchOptions(launcher=launcher, threads_per_job=threads_per_job, partition=partition,
                                time_min=time_min, slurm=tuple(slurm or ()))
        if dry_run:
            print(sweeping.dry_run(args, options, samples_per_second))
            return
        folder = sweeping.run_study(args, options)
        print(sweeping.jobs_text(folder), file=sys.stderr)
    print(folder)


# --- bench (throughput) ---------------------------------------------------------------------------


@app.command()
def bench(
    overrides: Overrides = None,
    seconds: Annotated[float, typer.Option(min=0.1, help="Seconds of recorded workload per stage and round.")] = 2.0,
    rounds: Annotated[int, typer.Option(min=1, help="Interleaved rounds; each figure is the median.")] = 5,
    out: Annotated[Optional[Path], typer.Option(help="Also write the JSON line to this file.")] = None,
    physics_only: Annotated[bool, typer.Option(help="Measure only (1) the ceiling and (2) gaitlab's vec env.")] = False,
) -> None:
    """Measure samples/s of the physics ceiling, the vec envs, the PPO update and training.

    Overrides select what is measured, e.g. robot=berkeley_humanoid sim=fast train.n_envs=8
    train.threads=1. Run it on an idle machine: other work on the cores changes every figure.
    """
    with _reported_errors():
        from gaitlab.bench import run_bench
        from gaitlab.config import compose
        from gaitlab.runs import write_atomic

        result = run_bench(compose(overrides or []), seconds=seconds, rounds=rounds, physics_only=physics_only)
    print(result.table())
    print(result.json())
    if out is not None:
        write_atomic(out, result.json() + "\n")


@app.command()
def fidelity(
    overrides: Overrides = None,
    run: Annotated[Optional[Path], typer.Option(help="Replay this run's policy actions (taken at 2 kHz).")] = None,
    seconds: Annotated[float, typer.Option(min=0.3, help="Length of the replayed action sequence (the table "
                                                         "shows every 0.3 s).")] = 1.8,
    seeds: Annotated[int, typer.Option(min=1, help="Action sequences (or reset seeds) to compare.")] = 3,
) -> None:
    """Compare a physics preset such as sim=fast with the paper's 2 kHz under the same actions.

    Prints pelvis and foot-height differences over time, the worst over the seeds.
    """
    with _reported_errors():
        from gaitlab.config import compose
        from gaitlab.fidelity import worst_divergence

        candidate = compose(overrides or [])
        worst = worst_divergence(candidate, run, seconds, seeds)
    source = f"policy of {run}" if run is not None else "smooth random actions"
    ended = float(worst.index[-1])
    if ended < seconds - candidate.sim.control_period / 2:  # rollout_states stops where an episode ends
        print(f"gaitlab: the rollouts end at {ended:g} s of {seconds:g}: the episodes ended (a fall) under "
              "these actions", file=sys.stderr)
    print(f"sim={candidate.sim.name} vs sim=paper, {source}, worst of {seeds} seeds (mm):")
    marks = [t for t in worst.index if round(t / 0.3, 6).is_integer()]
    print((worst.loc[marks] * 1000).round(2).to_string())


def main() -> None:
    app()


if __name__ == "__main__":
    main()
