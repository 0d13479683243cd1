"""Errors whose message is the one line a user sees (docs/DESIGN.md "Reliability"); importing this loads no torch."""


class ConfigError(ValueError):
    """A bad config key, value, profile or algorithm name."""


class EnvError(ValueError):
    """An environment id that cannot run."""


class RunFolderError(ValueError):
    """A run folder that holds a different run."""


class DivergedError(RuntimeError):
    """A non-finite loss: the run stops and records why, writing no garbage row."""
