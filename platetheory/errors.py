"""Exceptions shared by the whole toolkit.

Every bad value raises :class:`ParameterError`, which names the parameter, the
value received and the valid range, so that a CLI can print it as one line.
A solve of valid input that fails raises a :class:`SolverError`.
"""

__all__ = ["GelsheetsError", "ParameterError", "SolverError", "NoSolutionError"]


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


class SolverError(GelsheetsError):
    """A solve of valid input failed: no convergence, no stability verdict.

    The command line ends with exit code 1 for these; bad input
    (:class:`ParameterError`, :class:`NoSolutionError`) ends with 2.
    """


class NoSolutionError(GelsheetsError, ValueError):
    """An equation of the model has no root, or no unique one, for the given data (bad input)."""
