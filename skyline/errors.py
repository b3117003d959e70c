"""Exceptions with messages that name the offending file or config key."""


class SkylineError(Exception):
    """Base class of every error skyline raises on purpose."""


class BadInputError(SkylineError, ValueError):
    """An input file is missing, unreadable, empty, truncated or of the wrong shape.

    The message always starts with the path of the file.
    """

    def __init__(self, path, reason):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


class ConfigError(SkylineError, ValueError):
    """The configuration is invalid; the message names the key."""


class SchemaError(SkylineError, ValueError):
    """A Parquet file or data frame does not follow its documented schema."""
