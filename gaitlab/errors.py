"""Errors that the CLI reports as one line on stderr (exit code 2), never as a traceback."""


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
