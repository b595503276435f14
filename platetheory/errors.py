"""Exceptions shared by the whole toolkit.

Every bad value raises :class:`ParameterError`, which names the parameter, the
value received and the valid range, so that a CLI can print it as one line.
"""

__all__ = ["GelsheetsError", "ParameterError", "NoSolutionError"]


class GelsheetsError(Exception):
    """Base class of every error raised on purpose by gelsheets."""


class ParameterError(GelsheetsError, ValueError):
    """A parameter is missing, of the wrong type or outside its valid range.

    Parameters
    ----------
    name : str
        Name of the parameter as the user wrote it (argument, field or TOML key).
    value : object
        The offending value.
    valid : str
        Human-readable valid range, e.g. ``"finite, > 0 Pa"``.
    """

    def __init__(self, name, value, valid):
        self.name = name
        self.value = value
        self.valid = valid
        super().__init__(f"{name} = {value!r} is invalid; valid: {valid}")


class NoSolutionError(GelsheetsError, ValueError):
    """An equation of the model has no root, or no unique one, for the given data."""
