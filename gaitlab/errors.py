"""Errors that the CLI reports as one line on stderr (exit code 2), never as a traceback."""


def first_line(error: BaseException) -> str:
    """An exception's message cut to its first line (its type's name when it has none), for one-line errors."""
    text = str(error).strip() or type(error).__name__
    return text.splitlines()[0]


class GaitlabError(Exception):
    """A problem the user can fix: the message says what and how."""


class ConfigError(GaitlabError):
    """An unknown group, option or key, or a value outside what is allowed."""


class RunFolderError(GaitlabError):
    """A run or study folder that is missing, incomplete or unreadable."""


class ModelLoadError(GaitlabError):
    """The robot's MJCF could not be found, downloaded or compiled."""


class Interrupted(GaitlabError):
    """Training stopped on SIGINT/SIGTERM after saving a checkpoint."""


class RunFailed(GaitlabError):
    """Training raised; the traceback is in the run's error.log."""
