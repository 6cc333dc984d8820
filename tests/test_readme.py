"""The commands that README.md, the user guides in docs/ and `gaitlab train --help` show run as written:
their config parses.

Trainings are not started (each would take an hour): every `gaitlab train` line composes its
config (a branch from a checkpoint, against a saved recipe config), every `gaitlab sweep` line
plans its study, and every `gaitlab eval` line's overrides load against the policy it names.
"""

import re
import shlex
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from gaitlab import config
from gaitlab.cli import app
from gaitlab.sweep import plan

ROOT = Path(__file__).resolve().parents[1]
ANY_STYLE = ROOT / "assets" / "policies" / "any-style"


def _commands(text: str) -> list[list[str]]:
    """The `gaitlab ...` commands of code (indented lines and fenced blocks), without their trailing
    comments, a line ending in a backslash joined with the next."""
    commands, fenced, pending = [], False, ""
    for line in text.splitlines():
        if line.strip().startswith("```"):
            fenced = not fenced
            continue
        code = pending + line.strip()
        pending = ""
        if code.endswith("\\") and (fenced or line.startswith("    ")):
            pending = code[:-1] + " "
            continue
        placeholder = any(mark in code for mark in ("$", "<", "[--", " [KEY"))  # a usage pattern, not a command
        if (fenced or line.startswith("    ")) and code.startswith("gaitlab ") and not placeholder:
            commands.append(shlex.split(code.split("  #", 1)[0].split(" # ", 1)[0]))
    return commands


README = _commands((ROOT / "README.md").read_text())
GUIDES = [command for guide in sorted((ROOT / "docs").glob("*.md")) for command in _commands(guide.read_text())]
TRAIN_HELP = _commands(CliRunner().invoke(app, ["train", "--help"], terminal_width=200).stdout.replace("\n  ", "\n    "))


def _arguments(verb: str, words: list[str]) -> list[str]:
    """`words` without the command's options and their values (`--launcher local`, `--dry-run`)."""
    flags = {name for param in typer.main.get_command(app).commands[verb].params
             if getattr(param, "is_flag", False) for name in param.opts}
    arguments, skip = [], False
    for word in words:
        if skip:
            skip = False
        elif word.startswith("--"):
            skip = "=" not in word and word not in flags
        else:
            arguments.append(word)
    return arguments


def _check(command: list[str]) -> None:
    verb = command[1]
    args = _arguments(verb, command[2:])
    if verb == "train":
        resume = [arg for arg in args if arg.startswith("resume=")]
        rest = [arg for arg in args if not arg.startswith("resume=")]
        if not resume:
            config.compose(rest)
        elif resume[0].endswith(".zip"):  # a branch: a new experiment from a recipe run's config
            config.from_container(config.to_container(config.compose([])), rest, allow_groups=True)
        else:  # a resume may change only what does not change the experiment
            assert all(config.override_key(arg) in config.EXPERIMENT_NEUTRAL_KEYS for arg in rest), command
    elif verb == "sweep":
        plan([arg for arg in args if not arg.startswith("resume=")])
    elif verb == "eval" and len(args) > 1:
        run = Path(args[0]) if (ROOT / args[0]).exists() else ANY_STYLE
        config.load(ROOT / run / "config.yaml", [arg for arg in args[1:] if "=" in arg], allow_groups=True)


@pytest.mark.parametrize("command", README + GUIDES + TRAIN_HELP, ids=" ".join)
def test_each_documented_command_parses_as_written(command):
    _check(command)


def test_the_documented_options_exist():
    for command in README + GUIDES:
        options = [arg.split("=")[0] for arg in command if arg.startswith("--")]
        if options:
            helped = CliRunner().invoke(app, [command[1], "--help"], terminal_width=200).stdout
            assert all(re.search(rf"{option}\b", helped) for option in options), command


def test_the_top_level_help_gives_each_command_a_whole_line():
    helped = CliRunner().invoke(app, ["--help"], terminal_width=200).stdout
    assert not re.search(r"\(e\.g\.\s*$", helped, re.MULTILINE)


def test_version_and_the_default_of_each_config_group_are_shown():
    import gaitlab

    shown = CliRunner().invoke(app, ["--version"])
    assert shown.exit_code == 0 and shown.stdout.startswith(f"gaitlab {gaitlab.__version__}")
    helped = CliRunner().invoke(app, ["train", "--help"], terminal_width=200).stdout
    for group, option in {"style": "paper", "command": "forward", "ppo": "stable", "sim": "fast", "robot": "cassie",
                          "dynamics": "nominal"}.items():
        assert re.search(rf"^\s*{group}: .*\b{option} \(default\)", helped, re.MULTILINE), group
