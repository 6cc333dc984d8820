"""The `gaitlab` command: thin wrappers over the library, one call each."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Iterator, Optional

import typer

from gaitlab.config import GROUPS, group_options
from gaitlab.errors import GaitlabError

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    help="Learn bipedal gaits with custom styles from sine-wave references (Cassie, MuJoCo, PPO).",
)


@app.callback()
def _root() -> None:
    """Learn bipedal gaits with custom styles from sine-wave references (Cassie, MuJoCo, PPO)."""


def _groups_help() -> str:
    lines = [f"{group}: {', '.join(group_options(group))}" for group in GROUPS]
    return ("Config groups and their options (pick one with GROUP=OPTION; any field with "
            "GROUP.FIELD=VALUE, e.g. style.clearance=0.16 command.vx=0.3 train.seed=1):\n\n" + "\n\n".join(lines))


Overrides = Annotated[
    Optional[list[str]],
    typer.Argument(help="Hydra overrides: GROUP=OPTION or KEY=VALUE.", show_default=False),
]


@contextmanager
def _reported_errors() -> Iterator[None]:
    """User errors become one line on stderr and exit code 2; interruptions exit 130."""
    from gaitlab.train import Interrupted, RunFailed

    try:
        yield
    except Interrupted as error:
        print(f"gaitlab: {error}", file=sys.stderr)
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
    if len(resume) > 1:
        raise GaitlabError("resume= given more than once")
    return (resume[0] if resume else None), rest


@app.command(epilog=_groups_help())
def train(overrides: Overrides = None) -> None:
    """Train one PPO policy; the run folder goes to runs/<name>/.

    resume=RUN continues an interrupted run from its last checkpoint (KEY=VALUE overrides such as
    train.total_timesteps=... still apply).
    """
    with _reported_errors():
        from gaitlab import train as training
        from gaitlab.config import compose

        resume, rest = _split_resume(overrides or [])
        run = training.resume(resume, rest) if resume else training.train(compose(rest))
    print(run.root)


# --- eval / plot / render (evaluation and figures) ----------------------------------------------


# --- sweep (studies) ------------------------------------------------------------------------------


# --- bench (throughput) ---------------------------------------------------------------------------


@app.command()
def bench(
    overrides: Overrides = None,
    seconds: Annotated[float, typer.Option(help="Seconds per stage and round.")] = 3.0,
    rounds: Annotated[int, typer.Option(help="Interleaved rounds; each figure is the median.")] = 3,
    out: Annotated[Optional[Path], typer.Option(help="Also write the JSON line to this file.")] = None,
) -> None:
    """Measure samples/s of the physics ceiling, the vec envs, the PPO update and training.

    Overrides select what is measured, e.g. sim=fast train.n_envs=8 train.threads=1. Run it on an
    idle machine: other work on the cores changes every figure.
    """
    with _reported_errors():
        from gaitlab.bench import run_bench
        from gaitlab.config import compose
        from gaitlab.runs import write_atomic

        result = run_bench(compose(overrides or []), seconds=seconds, rounds=rounds)
    print(result.table())
    print(result.json())
    if out is not None:
        write_atomic(out, result.json() + "\n")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
